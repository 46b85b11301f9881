# An example drag law built outside the sqdem source tree.
cmake_minimum_required(VERSION 3.18)
project(stokes_example_plugin LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(sqdem REQUIRED)
sqdem_add_plugin(stokes-example CATEGORY drag SOURCES stokes_example.cpp)
