# The deployed safety filter: interface, identity, value shields, Q-CBF projection.
add_library(s2c_filter STATIC filter.cpp networks.cpp learned.cpp)
target_link_libraries(s2c_filter PUBLIC s2c_nn s2c_base)
