# Plugins that the loader must refuse cleanly (tests/cli/plugin_loading_test.sh),
# built into their own folder, never installed and never on the default path.
set(dir "${CMAKE_CURRENT_BINARY_DIR}/plugins")
sqdem_add_plugin(null-record CATEGORY observer SOURCES null_record.cpp OUTPUT_DIRECTORY "${dir}" NO_INSTALL)
sqdem_add_plugin(data-record CATEGORY observer SOURCES data_record.cpp OUTPUT_DIRECTORY "${dir}" NO_INSTALL)
# A constructor that rejects a parameter the schema cannot (a zero vector).
sqdem_add_plugin(direction-probe CATEGORY observer SOURCES direction_probe.cpp OUTPUT_DIRECTORY "${dir}"
  NO_INSTALL)
# Not a shared library at all.
file(WRITE "${dir}/sqdem-drag-not-a-library.so" "this is a text file\n")
set(SQDEM_TEST_PLUGIN_DIR "${dir}" PARENT_SCOPE)
