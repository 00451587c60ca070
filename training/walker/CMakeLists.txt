target_sources(s2c_training PRIVATE walker_env.cpp trainer.cpp eval.cpp)
