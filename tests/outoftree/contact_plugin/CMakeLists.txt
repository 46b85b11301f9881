# An example contact law built outside the sqdem source tree.
cmake_minimum_required(VERSION 3.18)
project(spring_example_plugin LANGUAGES C CXX)  # C: find_package(sqdem) finds MPI's C part
set(CMAKE_CXX_STANDARD 17)
find_package(sqdem REQUIRED)
sqdem_add_plugin(spring-example CATEGORY contact SOURCES spring_example.cpp)
