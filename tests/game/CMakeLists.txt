s2c_add_test(test_game SOURCES test_geometry.cpp test_referee.cpp LIBS s2c_game)
