add_library(s2c_training INTERFACE)
