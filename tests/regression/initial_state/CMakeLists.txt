add_test(NAME initial_state COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/initial_state_test.sh" $<TARGET_FILE:sqdem>
  "${CMAKE_CURRENT_SOURCE_DIR}/settle_box.yaml" "${CMAKE_CURRENT_BINARY_DIR}/work")
set_tests_properties(initial_state PROPERTIES LABELS "regression" TIMEOUT 300)
