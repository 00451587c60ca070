add_library(s2c_filter INTERFACE)
