# Pressure-equation solver: discretisation order against manufactured
# solutions, null-space handling, rank invariance, solver failure, reuse.
sqdem_add_test(pressure_convergence SOURCES test_pressure_convergence.cpp RANKS 1 2 LABELS verification)
sqdem_add_test(pressure_solver SOURCES test_pressure_solver.cpp RANKS 1 2 LABELS verification)
