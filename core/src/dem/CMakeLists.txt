target_sources(sqdem_core PRIVATE interfaces.cpp)
