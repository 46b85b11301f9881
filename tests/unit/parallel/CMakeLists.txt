# Distributed particles (issue 16): the Zoltan2 partition, the particle
# exchange and the distributed DEM step, on 1-4 ranks (3 and 4 oversubscribed).
sqdem_add_test(parallel_particles SOURCES test_parallel_particles.cpp RANKS 1 2 3 4 LABELS parallel)
sqdem_add_test(distributed_dem SOURCES test_distributed_dem.cpp RANKS 1 2 3 4 LABELS parallel)
# The observers' reductions over ranks (ObserverComm, order statistics, dispersion, Lacey cells).
sqdem_add_test(observer_comm SOURCES test_observer_comm.cpp RANKS 1 2 3 LABELS parallel)
add_dependencies(test_distributed_dem sqdem_contact_hertz_mindlin)
