add_test(NAME restart_bit_exact COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/restart_test.sh" $<TARGET_FILE:sqdem>
  "${CMAKE_CURRENT_SOURCE_DIR}/tumbling_box.yaml" "${CMAKE_CURRENT_BINARY_DIR}/work")
set_tests_properties(restart_bit_exact PROPERTIES LABELS "regression" TIMEOUT 600)
# CFD-DEM: the gas state is in the checkpoint too.
add_test(NAME restart_bit_exact_coupled COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/restart_test.sh" $<TARGET_FILE:sqdem>
  "${CMAKE_CURRENT_SOURCE_DIR}/coupled_bed.yaml" "${CMAKE_CURRENT_BINARY_DIR}/work_coupled" interval-only)
set_tests_properties(restart_bit_exact_coupled PROPERTIES LABELS "regression" TIMEOUT 600)
