sqdem_add_test(contact_broad_phase SOURCES test_broad_phase.cpp LABELS contact unit)
sqdem_add_test(contact_equal_exponent SOURCES test_equal_exponent.cpp LABELS contact unit)
