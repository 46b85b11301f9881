# Pressure solver: setup/solve time and iterations per cell count and
# hierarchy policy (run.sh runs it on 1 and 2 ranks and writes RESULTS.md).
add_executable(bench_pressure bench_pressure.cpp)
target_link_libraries(bench_pressure PRIVATE sqdem_core sqdem_warnings)
