target_sources(sqdem_core PRIVATE deck_schema.cpp drag_study.cpp run.cpp scene_schema.cpp scene_assembly.cpp
  scene_run_dem_and_cfd_dem.cpp scene_particles.cpp analyze.cpp mpi_observer_comm.cpp
  blow_up_guard.cpp rank_warnings.cpp)
