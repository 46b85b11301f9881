# One folder per model; each folder's CMakeLists.txt is one sqdem_add_plugin() line.
foreach(category drag contact mixing)
  file(GLOB dirs LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/${category}/*")
  foreach(dir ${dirs})
    if(IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt")
      add_subdirectory("${dir}")
    endif()
  endforeach()
endforeach()
