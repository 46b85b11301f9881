target_sources(sqdem_core PRIVATE dpvm.cpp cfd_dem_coupler.cpp coupling_schema.cpp)
