sqdem_add_test(coupling_dpvm SOURCES test_dpvm.cpp LABELS coupling unit)
