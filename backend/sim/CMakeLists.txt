add_library(s2c_sim INTERFACE)
