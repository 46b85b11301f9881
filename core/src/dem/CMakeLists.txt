target_sources(sqdem_core PRIVATE interfaces.cpp shape_table.cpp dem_solver.cpp insertion.cpp)
target_sources(sqdem_core PRIVATE integrator.cpp)
# The step's kernels call sqrt; without errno it is one instruction with no
# libm fallback branch (values are unchanged: only errno is never set).
# TARGET_DIRECTORY: the target is defined in core/ (without it the option
# never reached the compiler).
set_source_files_properties(dem_solver.cpp integrator.cpp TARGET_DIRECTORY sqdem_core
                            PROPERTIES COMPILE_OPTIONS -fno-math-errno)
