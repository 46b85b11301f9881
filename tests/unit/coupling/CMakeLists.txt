sqdem_add_test(coupling_dpvm SOURCES test_dpvm.cpp LABELS coupling unit)
# The gas-slab / particle-window seam on 1-4 ranks (3 and 4 oversubscribed).
sqdem_add_test(coupling_cell_halo SOURCES test_cell_halo.cpp RANKS 1 2 3 4 LABELS coupling unit)
