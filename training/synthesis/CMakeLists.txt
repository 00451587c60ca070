target_sources(s2c_training PRIVATE safety_game.cpp sac.cpp synthesizer.cpp filter_eval.cpp)
