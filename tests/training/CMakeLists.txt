s2c_add_test(test_training_math SOURCES test_gae.cpp test_cpo_step.cpp test_methods.cpp LIBS s2c_training)
s2c_add_test(test_synthesis SOURCES test_synthesis.cpp LIBS s2c_training LABELS e2e TIMEOUT 600)
s2c_add_test(test_training_runs SOURCES test_learning.cpp test_resume.cpp test_baselines.cpp
             LIBS s2c_training LABELS "e2e;slow" TIMEOUT 900)
# Fidelity to the paper and the reference implementations (issue 13); seconds in all.
s2c_add_test(test_fidelity SOURCES test_fidelity_cpo.cpp test_fidelity_configs.cpp LIBS s2c_training)
s2c_add_test(test_fidelity_runs SOURCES test_fidelity_select.cpp test_fidelity_synthesis.cpp
             LIBS s2c_training LABELS e2e TIMEOUT 300)
# s2c walker train / eval: learning, resume, bad configs, the shipped walker's tracking (seconds each).
s2c_add_test(test_walker_train SOURCES test_walker_train.cpp LIBS s2c_training TIMEOUT 300)
target_compile_definitions(test_walker_train PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_walker_train s2c)
# s2c exploit: a trained best response (learning, resume, the frozen seat's filter, bad input); seconds each.
s2c_add_test(test_exploit SOURCES test_exploit.cpp LIBS s2c_training TIMEOUT 300)
target_compile_definitions(test_exploit PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_exploit s2c)
# S2C's ablations (issue 13): the registry, the pool's sampling key, the experiment's ablation stage; seconds each.
s2c_add_test(test_ablations SOURCES test_ablations.cpp LIBS s2c_training TIMEOUT 300)
target_compile_definitions(test_ablations PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_ablations s2c)
# The registries as the only lists (issue 18): a test-only method and robot through config, sim and train; seconds.
s2c_add_test(test_registry SOURCES test_registry.cpp LIBS s2c_training TIMEOUT 300)
s2c_add_test(test_plan SOURCES test_plan.cpp LIBS s2c_training)
