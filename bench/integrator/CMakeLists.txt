# Integrator throughput (ns per particle-step) per rotation path, beside the
# energy error reached on a torque-free tumbling population.
add_executable(bench_integrator bench_integrator.cpp)
target_link_libraries(bench_integrator PRIVATE sqdem_core sqdem_warnings)
