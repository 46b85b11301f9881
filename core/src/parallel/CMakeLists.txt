# Distributed particles (issue 16, docs/distributed-dem.md): Zoltan2
# partition, particle exchange, the distributed DEM step.
target_sources(sqdem_core PRIVATE particle_partition.cpp particle_exchange.cpp distributed_dem.cpp id_history.cpp)
