# Gas phase: structured grid and the pressure-equation solver (Tpetra/Belos/MueLu).
target_sources(sqdem_core PRIVATE structured_grid.cpp pressure_solver.cpp)
# Deck schema of the solver options (kept apart: no Trilinos headers).
target_sources(sqdem_core PRIVATE pressure_solver_schema.cpp)
# Volume-averaged Navier-Stokes on a MAC grid with PISO (gas_solver.hpp).
target_sources(sqdem_core PRIVATE gas_solver.cpp)
# Deck section `gas` and the solver factory (no Trilinos headers).
target_sources(sqdem_core PRIVATE gas_schema.cpp)
# HDF5 + XDMF snapshots of the gas fields.
target_sources(sqdem_core PRIVATE gas_output.cpp)
# Band Cholesky: the exact per-rank block solver of the pressure preconditioner on small grids.
target_sources(sqdem_core PRIVATE banded_cholesky.cpp)
