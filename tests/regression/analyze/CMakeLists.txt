add_test(NAME analyze_equals_run COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/analyze_test.sh" $<TARGET_FILE:sqdem>
  "${CMAKE_CURRENT_SOURCE_DIR}/free_fall.yaml" "${CMAKE_CURRENT_BINARY_DIR}/work")
set_tests_properties(analyze_equals_run PROPERTIES LABELS "regression")
