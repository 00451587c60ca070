s2c_add_test(test_nn SOURCES test_mlp.cpp test_distributions.cpp test_optim.cpp test_checkpoint.cpp LIBS s2c_nn)
# Separate binary: it interposes malloc to prove the single-sample paths do not allocate.
s2c_add_test(test_nn_noalloc SOURCES test_noalloc.cpp LIBS s2c_nn)
