# Out-of-tree proof: install sqdem into a temporary prefix (only the plugin
# API headers), build the example drag law, contact law and observer of
# docs/plugins.md against it with find_package(sqdem), run them in decks
# from the installed app, and check that plugins built with another
# libstdc++ ABI or debug mode are refused cleanly. The core is not rebuilt.
add_test(NAME out_of_tree_plugin COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/run.sh" "${PROJECT_BINARY_DIR}"
  "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/work")
set_tests_properties(out_of_tree_plugin PROPERTIES LABELS "install" RUN_SERIAL TRUE)

# The plugin API headers may not change without a bump of kPluginAbiVersion.
add_test(NAME plugin_api_hash COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DMODE=check
  -P ${PROJECT_SOURCE_DIR}/cmake/PluginApiHash.cmake)
set_tests_properties(plugin_api_hash PROPERTIES LABELS "install")
