sqdem_add_test(pressure_solver_deck SOURCES test_pressure_solver_deck.cpp RANKS 1 2)
