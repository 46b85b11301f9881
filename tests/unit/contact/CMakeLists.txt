sqdem_add_test(contact_broad_phase SOURCES test_broad_phase.cpp LABELS contact unit)
