add_library(s2c_comm INTERFACE)
