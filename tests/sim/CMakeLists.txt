s2c_add_test(test_sim SOURCES test_world.cpp test_robots.cpp test_vec_env.cpp test_gait.cpp test_go2walk.cpp LIBS s2c_sim)
