# Gas phase (volume-averaged Navier-Stokes, PISO): verification against
# closed-form solutions and conservation laws, on 1 and 2 ranks.
sqdem_add_test(gas_taylor_green SOURCES test_gas_taylor_green.cpp RANKS 1 2 LABELS verification)
sqdem_add_test(gas_channel SOURCES test_gas_channel.cpp RANKS 1 2 LABELS verification)
sqdem_add_test(gas_conservation SOURCES test_gas_conservation.cpp RANKS 1 2 LABELS verification)
sqdem_add_test(gas_deck SOURCES test_gas_deck.cpp RANKS 1 2 LIBRARIES HDF5::HDF5 LABELS verification)
