find_package(nlohmann_json REQUIRED)
target_sources(sqdem_core PRIVATE run_directory.cpp)
target_link_libraries(sqdem_core PRIVATE nlohmann_json::nlohmann_json)
target_sources(sqdem_core PRIVATE particle_snapshots.cpp checkpoint.cpp memory_budget.cpp)
