# An example observer built outside the sqdem source tree.
cmake_minimum_required(VERSION 3.18)
project(height_example_plugin LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(sqdem REQUIRED)
sqdem_add_plugin(height-example CATEGORY observer SOURCES height_example.cpp)
