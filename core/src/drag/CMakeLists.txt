target_sources(sqdem_core PRIVATE drag_law.cpp)
