sqdem_add_test(geometry_kernels SOURCES test_kernels.cpp LABELS geometry)
