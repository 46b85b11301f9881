target_sources(sqdem_core PRIVATE deck_schema.cpp drag_study.cpp run.cpp dem_scene.cpp analyze.cpp
  blow_up_guard.cpp)
