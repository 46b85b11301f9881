# The gas-phase observer plugins (pressure-probes, bed-height, time-average,
# umf-ramp) loaded through the registry and fed synthetic gas and particle
# frames with closed-form answers.
sqdem_add_test(gas_observers SOURCES test_pressure_probes.cpp test_bed_height.cpp test_time_average.cpp
  test_umf_ramp.cpp)
# The plugins must exist before the tests dlopen them from the build tree.
add_dependencies(test_gas_observers sqdem_observer_pressure_probes sqdem_observer_bed_height
  sqdem_observer_time_average sqdem_observer_umf_ramp)
