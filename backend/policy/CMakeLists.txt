# Deployed task policies: normalizer + Gaussian actor + metadata.
add_library(s2c_policy STATIC task_policy.cpp)
target_link_libraries(s2c_policy PUBLIC s2c_nn s2c_base)
