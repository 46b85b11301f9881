# Gas solver: time per PISO step and per pressure solve from 1e3 to 1e6 cells,
# hierarchy reuse on/off; Taylor-Green run time against error (run.sh).
add_executable(bench_gas bench_gas.cpp)
target_link_libraries(bench_gas PRIVATE sqdem_core sqdem_warnings)
# Gas step on bed grids (10^3-10^5 cells) with a frozen bed and a rising bubble (beds.sh).
add_executable(bench_gas_beds bench_gas_beds.cpp)
target_link_libraries(bench_gas_beds PRIVATE sqdem_core sqdem_warnings)
