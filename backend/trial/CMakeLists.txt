add_library(s2c_trial INTERFACE)
