target_sources(s2c_training PRIVATE experiment.cpp)
