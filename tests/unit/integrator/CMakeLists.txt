sqdem_add_test(integrator SOURCES test_integrator.cpp LABELS integrator unit)
