# End-to-end tests of the `s2c` executable: exit codes, outputs, files.
s2c_add_test(test_cli SOURCES test_cli_sim.cpp LIBS s2c_base LABELS e2e)
target_compile_definitions(test_cli PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_cli s2c)

# The whole pipeline on the CI-sized config (minutes): a complete, consistent report.
s2c_add_test(test_cli_experiment SOURCES test_cli_experiment.cpp LIBS s2c_training LABELS "e2e;slow" TIMEOUT 1200)
target_compile_definitions(test_cli_experiment PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_cli_experiment s2c)

# Training, synthesis and filter-eval from the command line: outputs and bad input.
s2c_add_test(test_cli_train SOURCES test_cli_train.cpp LIBS s2c_base LABELS e2e TIMEOUT 600)
target_compile_definitions(test_cli_train PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_cli_train s2c)

# s2c ckpt inspect / export: numpy (Debian's python3-numpy, so /usr/bin/python3 first) reads the .npz back.
find_program(S2C_NUMPY_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(S2C_NUMPY_PYTHON python3 REQUIRED)
s2c_add_test(test_ckpt SOURCES test_ckpt.cpp LIBS s2c_policy s2c_nn s2c_base LABELS e2e)
target_compile_definitions(test_ckpt PRIVATE S2C_EXE="$<TARGET_FILE:s2c>" S2C_PYTHON="${S2C_NUMPY_PYTHON}")
add_dependencies(test_ckpt s2c)

# s2c lcm echo / stats / spy on a recorded .lcmlog and memq:// (seconds).
# LcmCmdUdpm: another process's udpm:// traffic, inside tests/tools/lcm-netns.
s2c_add_test(test_lcm_cmd SOURCES test_lcm_cmd.cpp LIBS s2c_comm LABELS e2e
             NETNS LcmCmdUdpm NETNS_TEST lcm_cmd_udpm_in_netns)
target_compile_definitions(test_lcm_cmd PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_lcm_cmd s2c)
