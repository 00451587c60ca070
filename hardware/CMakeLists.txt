add_library(s2c_hardware INTERFACE)
