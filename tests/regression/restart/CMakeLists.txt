add_test(NAME restart_bit_exact COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/restart_test.sh" $<TARGET_FILE:sqdem>
  "${CMAKE_CURRENT_SOURCE_DIR}/tumbling_box.yaml" "${CMAKE_CURRENT_BINARY_DIR}/work")
set_tests_properties(restart_bit_exact PROPERTIES LABELS "regression" TIMEOUT 600)
# CFD-DEM: the gas state is in the checkpoint too, with the pressure
# solver's hierarchy reuse, so a SIGINT at an arbitrary step continues bit
# for bit as well.
add_test(NAME restart_bit_exact_coupled COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/restart_test.sh" $<TARGET_FILE:sqdem>
  "${CMAKE_CURRENT_SOURCE_DIR}/coupled_bed.yaml" "${CMAKE_CURRENT_BINARY_DIR}/work_coupled" no-dense)
set_tests_properties(restart_bit_exact_coupled PROPERTIES LABELS "regression" TIMEOUT 600)
# The same on 2 MPI ranks: the gas and the particles distributed, each
# checkpoint one file written by both ranks (collective HDF5).
string(REPLACE ";" " " sqdem_launch_flags "${SQDEM_MPIEXEC_FLAGS}")
add_test(NAME restart_bit_exact_coupled.mpirun=2 COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/restart_test.sh"
  $<TARGET_FILE:sqdem> "${CMAKE_CURRENT_SOURCE_DIR}/coupled_bed.yaml" "${CMAKE_CURRENT_BINARY_DIR}/work_coupled_2"
  interval-only)
set_tests_properties(restart_bit_exact_coupled.mpirun=2 PROPERTIES LABELS "regression;mpi" TIMEOUT 600 PROCESSORS 2
  ENVIRONMENT "SQDEM_LAUNCH=${SQDEM_MPIEXEC} ${sqdem_launch_flags} ${MPIEXEC_NUMPROC_FLAG} 2")
# Stops (SIGINT in every phase, SIGKILL), damaged checkpoints, a finished
# run and changed decks: restart_test's self-comparison on a small pour.
add_test(NAME restart_robust COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/robust_restart_test.sh" $<TARGET_FILE:sqdem>
  "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/work_robust")
set_tests_properties(restart_robust PROPERTIES LABELS "regression" TIMEOUT 600)
# Observer::resume: a umf ramp stopped twice and continued gives the
# uninterrupted run's summary (a self-comparison).
add_test(NAME restart_observer_resume COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/observer_resume_test.sh"
  $<TARGET_FILE:sqdem> "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/work_resume")
set_tests_properties(restart_observer_resume PROPERTIES LABELS "regression" TIMEOUT 600)
