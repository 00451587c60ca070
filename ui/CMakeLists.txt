add_library(s2c_ui INTERFACE)
