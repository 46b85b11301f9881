sqdem_add_test(plugin_registry SOURCES test_registry.cpp)
add_dependencies(test_plugin_registry sqdem_drag_holzer_sommerfeld)
# A plugin that claims another ABI version, and one that is not a library
# at all, each in its own folder so they never reach the real plugin path.
set(bad_dir "${CMAKE_CURRENT_BINARY_DIR}/bad_plugins")
sqdem_add_plugin(abi-mismatch CATEGORY drag SOURCES abi_mismatch_plugin.cpp OUTPUT_DIRECTORY "${bad_dir}" NO_INSTALL)
string(REPEAT "this is not an ELF file. " 20 not_elf)
file(WRITE "${bad_dir}/sqdem-drag-corrupt.so" "${not_elf}\n")
add_dependencies(test_plugin_registry sqdem_drag_abi_mismatch)
target_compile_definitions(test_plugin_registry PRIVATE SQDEM_BAD_PLUGIN_DIR="${bad_dir}")
