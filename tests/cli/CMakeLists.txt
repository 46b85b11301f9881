# End-to-end checks of the sqdem command line: exit codes, located errors,
# the run directory, and JSON numbers against the published formulas.
add_test(NAME cli COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh" $<TARGET_FILE:sqdem>
  "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/work")
set_tests_properties(cli PROPERTIES LABELS "cli")

# Plugin loading safety, `check` building the model, `analyze` schedules.
add_subdirectory(test_plugins)
add_test(NAME cli_plugins COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/plugin_loading_test.sh" $<TARGET_FILE:sqdem>
  "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/plugins-work" "${SQDEM_TEST_PLUGIN_DIR}")
set_tests_properties(cli_plugins PROPERTIES LABELS "cli")

# The paper bed's observers refused with nonsense parameters (issue #18).
add_test(NAME cli_paper_bed_refusals COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/paper_bed_refusals.sh" $<TARGET_FILE:sqdem>
  "${PROJECT_SOURCE_DIR}")
set_tests_properties(cli_paper_bed_refusals PROPERTIES LABELS "cli")

# Issue 20: blow-ups, hangs, names that would escape the run directory,
# located messages for broken decks, huge and deeply nested decks.
add_test(NAME cli_robustness COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/robustness_test.sh" $<TARGET_FILE:sqdem>
  "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/work_robustness")
set_tests_properties(cli_robustness PROPERTIES LABELS "cli" TIMEOUT 600)
