target_sources(sqdem_core PRIVATE interfaces.cpp shape_table.cpp dem_solver.cpp insertion.cpp)
target_sources(sqdem_core PRIVATE integrator.cpp)
