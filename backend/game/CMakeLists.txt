# The safety-critical Markov game: geometry, rules, margins, adjudication, observation blocks.
add_library(s2c_game STATIC geometry.cpp rules.cpp referee.cpp features.cpp)
target_link_libraries(s2c_game PUBLIC s2c_base)
