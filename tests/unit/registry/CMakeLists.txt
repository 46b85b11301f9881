sqdem_add_test(plugin_registry SOURCES test_registry.cpp)
add_dependencies(test_plugin_registry sqdem_drag_holzer_sommerfeld)
# Plugins that claim another ABI version (in the section, or only in the
# record of a pre-5 plugin), and a file that is not a library
# at all, each in its own folder so they never reach the real plugin path.
set(bad_dir "${CMAKE_CURRENT_BINARY_DIR}/bad_plugins")
sqdem_add_plugin(abi-mismatch CATEGORY drag SOURCES abi_mismatch_plugin.cpp OUTPUT_DIRECTORY "${bad_dir}" NO_INSTALL)
target_compile_definitions(sqdem_drag_abi_mismatch PRIVATE PLUGIN_NAME="abi-mismatch")
sqdem_add_plugin(no-abi-section CATEGORY drag SOURCES abi_mismatch_plugin.cpp OUTPUT_DIRECTORY "${bad_dir}"
  NO_INSTALL)
target_compile_definitions(sqdem_drag_no_abi_section PRIVATE PLUGIN_NAME="no-abi-section" SQDEM_NO_ABI_SECTION)
string(REPEAT "this is not an ELF file. " 20 not_elf)
file(WRITE "${bad_dir}/sqdem-drag-corrupt.so" "${not_elf}\n")
add_dependencies(test_plugin_registry sqdem_drag_abi_mismatch sqdem_drag_no_abi_section)
target_compile_definitions(test_plugin_registry PRIVATE SQDEM_BAD_PLUGIN_DIR="${bad_dir}")
