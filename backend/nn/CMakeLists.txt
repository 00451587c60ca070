add_library(s2c_nn INTERFACE)
