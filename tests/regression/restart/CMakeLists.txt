add_test(NAME restart_bit_exact COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/restart_test.sh" $<TARGET_FILE:sqdem>
  "${CMAKE_CURRENT_SOURCE_DIR}/tumbling_box.yaml" "${CMAKE_CURRENT_BINARY_DIR}/work")
set_tests_properties(restart_bit_exact PROPERTIES LABELS "regression" TIMEOUT 600)
