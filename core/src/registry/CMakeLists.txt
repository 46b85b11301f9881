target_sources(sqdem_core PRIVATE registry.cpp plugin_abi.cpp plugin_file.cpp)
