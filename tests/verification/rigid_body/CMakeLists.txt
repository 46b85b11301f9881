sqdem_add_test(rigid_body SOURCES test_rigid_body.cpp LABELS integrator verification)
target_include_directories(test_rigid_body PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/integrator)
