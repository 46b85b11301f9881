# `sqdem run` on 1-4 ranks with the particles distributed from the main
# phase on (docs/distributed-dem.md): a DEM hopper and a CFD-DEM bed against
# one rank, and checkpoints of 2 ranks restarted on 1 and 3.
string(REPLACE ";" " " sqdem_launch_flags "${SQDEM_MPIEXEC_FLAGS}")
add_test(NAME distributed_run COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/distributed_run_test.sh" $<TARGET_FILE:sqdem>
  "${SQDEM_MPIEXEC}" "${sqdem_launch_flags}" "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/work")
set_tests_properties(distributed_run PROPERTIES LABELS "regression;mpi" TIMEOUT 900 PROCESSORS 2)
# A CFD-DEM checkpoint (one file, written by every rank collectively) of 2
# ranks restarted on 1, 3 and 4: round-off agreement with the uninterrupted run.
add_test(NAME distributed_cfd_dem_restart COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cfd_dem_restart_test.sh"
  $<TARGET_FILE:sqdem> "${SQDEM_MPIEXEC}" "${sqdem_launch_flags}"
  "${CMAKE_CURRENT_SOURCE_DIR}/../restart/coupled_bed.yaml" "${CMAKE_CURRENT_BINARY_DIR}/work_cfd_dem_restart")
set_tests_properties(distributed_cfd_dem_restart PROPERTIES LABELS "regression;mpi" TIMEOUT 600 PROCESSORS 2)
# The observers reduce over the ranks: their summaries on 1, 2 and 3 ranks agree.
add_test(NAME distributed_observers COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/distributed_observers_test.sh"
  $<TARGET_FILE:sqdem> "${SQDEM_MPIEXEC}" "${sqdem_launch_flags}" "${CMAKE_CURRENT_SOURCE_DIR}"
  "${CMAKE_CURRENT_BINARY_DIR}/work_observers")
set_tests_properties(distributed_observers PROPERTIES LABELS "regression;mpi" TIMEOUT 900 PROCESSORS 2)
