target_sources(sqdem_core PRIVATE schema.cpp params.cpp deck.cpp)
