target_sources(sqdem_core PRIVATE cell_halo.cpp dpvm.cpp cfd_dem_coupler.cpp coupling_schema.cpp)
