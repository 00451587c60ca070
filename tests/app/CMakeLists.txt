# End-to-end tests of the `s2c` executable: exit codes, outputs, files.
s2c_add_test(test_cli SOURCES test_cli_sim.cpp LIBS s2c_base LABELS e2e)
target_compile_definitions(test_cli PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_cli s2c)
