s2c_add_test(test_base SOURCES test_config.cpp test_base.cpp test_text.cpp test_progress.cpp LIBS s2c_base)
