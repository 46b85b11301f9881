# Particle snapshots, particles.xmf and checkpoints (issue 4 "Output and
# restart"). The XDMF test parses the file with expat, an XML parser
# independent of the writer, and opens the HDF5 datasets it names.
find_package(EXPAT REQUIRED)
sqdem_add_test(io_snapshots SOURCES test_snapshots.cpp LIBRARIES HDF5::HDF5 EXPAT::EXPAT LABELS io)
sqdem_add_test(io_checkpoint SOURCES test_checkpoint.cpp LABELS io)
sqdem_add_test(io_run_directory SOURCES test_run_directory.cpp LABELS io)

# tools/plot_snapshot.py on a run directory written by the C++ writer.
add_executable(io_write_sample_run write_sample_run.cpp)
target_link_libraries(io_write_sample_run PRIVATE sqdem_core sqdem_warnings)
set(io_sample_run_dir "${CMAKE_CURRENT_BINARY_DIR}/sample_run")
add_test(NAME io_sample_run COMMAND io_write_sample_run "${io_sample_run_dir}")
set_tests_properties(io_sample_run PROPERTIES FIXTURES_SETUP io_sample_run LABELS io)
add_test(NAME io_plot_snapshot
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/test_plot_snapshot.py"
          "${PROJECT_SOURCE_DIR}/tools/plot_snapshot.py" "${io_sample_run_dir}")
set_tests_properties(io_plot_snapshot PROPERTIES FIXTURES_REQUIRED io_sample_run LABELS "io;python")
# One checkpoint file written by every rank together (MPI-IO).
sqdem_add_test(io_checkpoint_collective SOURCES test_checkpoint_collective.cpp RANKS 1 2 3 LABELS io)
