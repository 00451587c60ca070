target_sources(s2c_training PRIVATE arena.cpp)
