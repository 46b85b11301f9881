sqdem_add_test(geometry_kernels SOURCES test_kernels.cpp LABELS geometry)
sqdem_add_test(geometry_properties SOURCES test_properties.cpp LABELS geometry)
