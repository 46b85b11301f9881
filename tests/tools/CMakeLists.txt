# Self-tests of the report scripts in tools/: each builds its own synthetic run
# directories (no simulation), runs the script with Debian's python3 (numpy,
# matplotlib, h5py, yaml) and checks its output against numbers computed in
# the test. Exit 77 = skipped (that python lacks a module).
set(SQDEM_DEBIAN_PYTHON /usr/bin/python3 CACHE FILEPATH "python3 with numpy, matplotlib, h5py and yaml for tools/")
add_test(NAME tools.paper_report
  COMMAND ${SQDEM_DEBIAN_PYTHON} "${CMAKE_CURRENT_SOURCE_DIR}/test_paper_report.py" "${CMAKE_CURRENT_SOURCE_DIR}/../.."
  "${CMAKE_CURRENT_BINARY_DIR}/paper_report_work")
set_tests_properties(tools.paper_report PROPERTIES LABELS "tools" SKIP_RETURN_CODE 77 TIMEOUT 300)
