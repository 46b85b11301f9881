sqdem_add_test(contact_broad_phase SOURCES test_broad_phase.cpp LABELS contact unit)
sqdem_add_test(contact_equal_exponent SOURCES test_equal_exponent.cpp LABELS contact unit)
sqdem_add_test(contact_narrow_phase_batch SOURCES test_narrow_phase_batch.cpp LABELS contact unit)
sqdem_add_test(contact_solve4 SOURCES test_solve4.cpp LABELS contact unit)
