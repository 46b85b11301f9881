# sqdem: CFD-DEM of super-quadric particles. See README.md and docs/.
cmake_minimum_required(VERSION 3.18)
# C is enabled because CMake's FindHDF5 needs it.
project(sqdem VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SQDEM_WERROR "Treat compiler warnings as errors" ON)
option(SQDEM_BUILD_TESTS "Build the test suite" ON)
option(SQDEM_BUILD_BENCH "Build the benchmarks" ON)

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

# Build-tree layout mirrors the install layout, so the plugin search
# (<dir of libsqdem_core>/sqdem/plugins) works in both.
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib")
set(SQDEM_PLUGIN_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib/sqdem/plugins")
set(SQDEM_PLUGIN_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/sqdem/plugins")

# Installed binaries find libsqdem_core next to them.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR};$ORIGIN/../..")
set(CMAKE_BUILD_RPATH_USE_ORIGIN ON)

find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(yaml-cpp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
include(SqdemTrilinos)   # sqdem::kokkos and sqdem::trilinos (Tpetra/Belos/MueLu)

# Warnings are bugs (DESIGN.md); third-party headers come in as SYSTEM.
add_library(sqdem_warnings INTERFACE)
target_compile_options(sqdem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual
  -Wnull-dereference -Wdouble-promotion -Wformat=2 $<$<BOOL:${SQDEM_WERROR}>:-Werror>)

include(SqdemPlugin)     # sqdem_add_plugin(), shared with out-of-tree plugins

add_subdirectory(core)
# Records the plugin API hashes after a bump of kPluginAbiVersion (the CTest
# test plugin_api_hash fails until then; cmake/PluginApiHash.cmake).
add_custom_target(plugin-api-hash COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DMODE=update
  -P ${PROJECT_SOURCE_DIR}/cmake/PluginApiHash.cmake VERBATIM)
add_subdirectory(plugins)
add_subdirectory(apps)

if(SQDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SQDEM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# CMake package: find_package(sqdem) for out-of-tree plugins.
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/sqdemConfig.cmake.in
  "${PROJECT_BINARY_DIR}/sqdemConfig.cmake"
  INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/sqdem")
write_basic_package_version_file("${PROJECT_BINARY_DIR}/sqdemConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/sqdemConfig.cmake"
  "${PROJECT_BINARY_DIR}/sqdemConfigVersion.cmake" cmake/SqdemPlugin.cmake DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/sqdem")
install(EXPORT sqdemTargets NAMESPACE sqdem::
  DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/sqdem")
install(FILES LICENSE README.md DESTINATION "${CMAKE_INSTALL_DOCDIR}")
install(FILES docs/plugins.md DESTINATION "${CMAKE_INSTALL_DOCDIR}")
