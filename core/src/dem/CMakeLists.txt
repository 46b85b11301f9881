target_sources(sqdem_core PRIVATE interfaces.cpp)
target_sources(sqdem_core PRIVATE integrator.cpp)
