# Gas solver: time per PISO step and per pressure solve from 1e3 to 1e6 cells,
# hierarchy reuse on/off; Taylor-Green run time against error (run.sh).
add_executable(bench_gas bench_gas.cpp)
target_link_libraries(bench_gas PRIVATE sqdem_core sqdem_warnings)
