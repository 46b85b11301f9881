# libsqdem_core: the library every plugin and the app link against.
# Each module folder under src/ adds its own sources with target_sources().
add_library(sqdem_core SHARED)
configure_file(include/sqdem/version.hpp.in
  "${PROJECT_BINARY_DIR}/include/sqdem/version.hpp" @ONLY)
target_include_directories(sqdem_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Kokkos and yaml-cpp appear in public headers (views, parameter nodes);
# Tpetra/Belos/MueLu stay private to a few .cpp files (compile cost, ABI).
target_link_libraries(sqdem_core
  PUBLIC sqdem_kokkos yaml-cpp MPI::MPI_CXX ${CMAKE_DL_LIBS}
  PRIVATE $<BUILD_INTERFACE:sqdem_trilinos> $<BUILD_INTERFACE:sqdem_warnings>
          HDF5::HDF5)
target_compile_definitions(sqdem_core PRIVATE SQDEM_BUILDING_CORE)
set_target_properties(sqdem_core PROPERTIES VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})

foreach(module registry deck drag geometry contact dem gas coupling analysis io sim parallel)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/src/${module}/CMakeLists.txt")
    add_subdirectory(src/${module})
  endif()
endforeach()

install(TARGETS sqdem_core sqdem_kokkos EXPORT sqdemTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# Only the plugin API is installed (docs/plugins.md); everything else in
# include/sqdem is internal to the core and its in-tree plugins.
install(DIRECTORY include/sqdem/plugin DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sqdem
  FILES_MATCHING PATTERN "*.hpp")
install(FILES "${PROJECT_BINARY_DIR}/include/sqdem/version.hpp"
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sqdem)
