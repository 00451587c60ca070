s2c_add_test(test_filter SOURCES test_filter.cpp LIBS s2c_filter)
