sqdem_add_test(geometry_kernels SOURCES test_kernels.cpp LABELS geometry)
sqdem_add_test(geometry_properties SOURCES test_properties.cpp LABELS geometry)
sqdem_add_test(geometry_projected_area SOURCES test_projected_area.cpp LABELS geometry)
# The `sqdem shape` command, compiled into the test so that it can be checked
# in-process (the app's other commands are not needed).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
sqdem_add_test(geometry_shape_command
  SOURCES test_shape_command.cpp ${PROJECT_SOURCE_DIR}/apps/sqdem/cmd_shape.cpp
  LIBRARIES CLI11::CLI11 nlohmann_json::nlohmann_json LABELS geometry)
target_include_directories(test_geometry_shape_command PRIVATE ${PROJECT_SOURCE_DIR}/apps/sqdem)
sqdem_add_test(geometry_nested_exponent SOURCES test_nested_exponent.cpp LABELS geometry)
sqdem_add_test(geometry_exp2_log2 SOURCES test_exp2_log2.cpp LABELS geometry)
sqdem_add_test(geometry_equal_exponent_pair SOURCES test_equal_exponent_pair.cpp LABELS geometry)
sqdem_add_test(geometry_exp2_log2_pair SOURCES test_exp2_log2_pair.cpp LABELS geometry)
