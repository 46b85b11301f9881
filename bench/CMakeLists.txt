# Benchmarks print tables of run time beside the error reached; they never
# pass or fail on time. Each subfolder with a CMakeLists.txt adds targets.
file(GLOB bench_dirs LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir ${bench_dirs})
  if(IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt")
    add_subdirectory("${dir}")
  endif()
endforeach()
