sqdem_add_plugin(pressure-probes CATEGORY observer SOURCES pressure_probes.cpp)
