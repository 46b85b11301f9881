# Test suite. Every test asserts physics or behaviour against an independent
# reference named in the test; none asserts on run time (bench/ measures that).
find_package(GTest REQUIRED)
include(GoogleTest)

set(SQDEM_MPIEXEC "${MPIEXEC_EXECUTABLE}")
# Tests run as root in CI; Open MPI refuses that without this flag.
set(SQDEM_MPIEXEC_FLAGS --allow-run-as-root --oversubscribe)

# sqdem_add_test(<name> SOURCES <src>... [RANKS <n>...] [LIBRARIES <lib>...] [LABELS <l>...])
# Builds one GoogleTest executable and registers it once per rank count;
# the CTest name carries the rank count, e.g. pressure_poisson.mpirun=2.
function(sqdem_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;RANKS;LIBRARIES;LABELS" ${ARGN})
  add_executable(test_${name} ${T_SOURCES})
  target_link_libraries(test_${name} PRIVATE sqdem_core sqdem_warnings sqdem_test_main ${T_LIBRARIES})
  if(NOT T_RANKS)
    add_test(NAME ${name} COMMAND test_${name})
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  else()
    foreach(n ${T_RANKS})
      add_test(NAME ${name}.mpirun=${n} COMMAND ${SQDEM_MPIEXEC} ${SQDEM_MPIEXEC_FLAGS}
        ${MPIEXEC_NUMPROC_FLAG} ${n} $<TARGET_FILE:test_${name}>)
      set_tests_properties(${name}.mpirun=${n} PROPERTIES PROCESSORS ${n} LABELS "mpi;${T_LABELS}")
    endforeach()
  endif()
endfunction()

# One main for all tests: initialises MPI and Kokkos around GoogleTest.
add_library(sqdem_test_main STATIC support/test_main.cpp)
target_link_libraries(sqdem_test_main PUBLIC sqdem_core GTest::gtest MPI::MPI_CXX sqdem_kokkos)
# Header-only helpers shared by the tests (tests/support/*.hpp).
target_include_directories(sqdem_test_main PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/support")

file(GLOB test_dirs LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/unit/*"
  "${CMAKE_CURRENT_SOURCE_DIR}/verification/*" "${CMAKE_CURRENT_SOURCE_DIR}/regression/*")
foreach(dir ${test_dirs})
  if(IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt")
    add_subdirectory("${dir}")
  endif()
endforeach()
foreach(dir outoftree cli tools fuzz)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
