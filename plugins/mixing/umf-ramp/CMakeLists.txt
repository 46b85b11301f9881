# The point probes are shared with pressure-probes (header-only).
sqdem_add_plugin(umf-ramp CATEGORY observer SOURCES umf_ramp.cpp)
target_include_directories(sqdem_observer_umf_ramp PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../pressure-probes)
