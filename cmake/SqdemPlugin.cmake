# sqdem_add_plugin(<name> CATEGORY <drag|contact|observer> SOURCES <src>... [LIBRARIES <lib>...]
#                  [OUTPUT_DIRECTORY <dir>] [NO_INSTALL])
#
# Builds one model as a MODULE library named sqdem-<category>-<name>.so, the
# file name the registry looks for when a deck names the model. Works in the
# sqdem source tree and, after find_package(sqdem), in any out-of-tree project.
function(sqdem_add_plugin name)
  cmake_parse_arguments(P "NO_INSTALL" "CATEGORY;OUTPUT_DIRECTORY" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT P_CATEGORY)
    message(FATAL_ERROR "sqdem_add_plugin(${name}): CATEGORY is required (drag, contact or observer)")
  endif()
  if(NOT P_SOURCES)
    message(FATAL_ERROR "sqdem_add_plugin(${name}): SOURCES is required")
  endif()
  string(MAKE_C_IDENTIFIER "sqdem_${P_CATEGORY}_${name}" target)
  add_library(${target} MODULE ${P_SOURCES})
  if(TARGET sqdem_core)
    target_link_libraries(${target} PRIVATE sqdem_core sqdem_warnings ${P_LIBRARIES})
  else()
    target_link_libraries(${target} PRIVATE sqdem::sqdem_core ${P_LIBRARIES})
  endif()
  set(out "${P_OUTPUT_DIRECTORY}")
  if(NOT out AND DEFINED SQDEM_PLUGIN_OUTPUT_DIRECTORY)
    set(out "${SQDEM_PLUGIN_OUTPUT_DIRECTORY}")
  endif()
  if(NOT out)
    set(out "${CMAKE_CURRENT_BINARY_DIR}")
  endif()
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME
    "sqdem-${P_CATEGORY}-${name}" LIBRARY_OUTPUT_DIRECTORY "${out}"
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  if(DEFINED SQDEM_PLUGIN_INSTALL_DIR AND TARGET sqdem_core AND NOT P_NO_INSTALL)
    install(TARGETS ${target} LIBRARY DESTINATION "${SQDEM_PLUGIN_INSTALL_DIR}")
  endif()
endfunction()
