add_library(s2c_game INTERFACE)
