s2c_add_test(test_filter SOURCES test_filter.cpp test_filter_batch.cpp LIBS s2c_filter)
