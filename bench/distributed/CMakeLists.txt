# Distributed DEM: 1 vs N ranks on a settled bed (bench/distributed/run.sh).
add_executable(bench_distributed_dem bench_distributed_dem.cpp)
target_link_libraries(bench_distributed_dem PRIVATE sqdem_core sqdem_warnings)
