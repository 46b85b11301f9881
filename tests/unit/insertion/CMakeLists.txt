sqdem_add_test(insertion SOURCES test_insertion.cpp)
