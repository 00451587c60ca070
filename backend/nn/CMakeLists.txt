# Eigen neural networks: MLP with backprop and JVP, optimizers, distributions,
# normalizer, checkpoint files. Depends on backend/base only.
add_library(s2c_nn STATIC activation.cpp checkpoint.cpp distributions.cpp fisher.cpp loss.cpp mlp.cpp
                          normalizer.cpp optim.cpp parallel.cpp)
target_link_libraries(s2c_nn PUBLIC s2c_base Eigen3::Eigen)
