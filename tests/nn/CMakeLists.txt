s2c_add_test(test_nn SOURCES test_mlp.cpp test_distributions.cpp test_optim.cpp test_checkpoint.cpp LIBS s2c_nn)
# Separate binary: it interposes malloc to prove the single-sample paths do not
# allocate. Sanitizers interpose malloc themselves, so the sanitizer build
# leaves it out (rather than registering tests that could only skip).
if(NOT S2C_SANITIZE)
  s2c_add_test(test_nn_noalloc SOURCES test_noalloc.cpp LIBS s2c_nn)
endif()
