# backend/console + hardware/twin: the pure pieces (the round machine's
# tables, timing, progress lines, manifests, estimation, the shared action
# laws), live rounds over memq:// with the twin in-process, the CLI (bad
# input, crash recovery after kill -9), and console + twin as separate
# processes over udpm:// inside the network namespace wrapper (label `lcm`).
s2c_add_test(test_console SOURCES test_console_unit.cpp test_round_machine.cpp test_console_live.cpp test_console_faults.cpp
             LIBS s2c_console s2c_hardware s2c_sim s2c_training)
target_compile_definitions(test_console PRIVATE S2C_CONSOLE_DOC="${PROJECT_SOURCE_DIR}/docs/CONSOLE.md")
s2c_add_test(test_console_loaders SOURCES test_methods_hostile.cpp LIBS s2c_console s2c_sim)

s2c_add_test(test_console_cli SOURCES test_console_cli.cpp LIBS s2c_console s2c_comm s2c_trial LABELS e2e
             NETNS ConsoleUdpm NETNS_TEST console_udpm_in_netns)
target_compile_definitions(test_console_cli PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_console_cli s2c)

# Hostile traffic and a full disk, console and twin as processes over udpm://
# (label `lcm`, inside tests/tools/lcm-netns): tests/tools/hostile_publisher
# floods every input channel for > 30 s while signed rounds are played; the
# disk-full run puts the store and logs on a small tmpfs in a private mount
# namespace.
s2c_add_test(test_console_hostile SOURCES test_console_hostile.cpp ${PROJECT_SOURCE_DIR}/tests/tools/hostile_publisher.cpp
             LIBS s2c_comm s2c_trial LABELS e2e NETNS ConsoleHostile NETNS_TEST console_hostile_in_netns)
target_compile_definitions(test_console_hostile PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_console_hostile s2c)
set_tests_properties(console_hostile_in_netns PROPERTIES TIMEOUT 240)
s2c_add_test(test_console_diskfull SOURCES test_console_diskfull.cpp LIBS s2c_comm s2c_trial SQLite::SQLite3
             LABELS e2e NETNS ConsoleDiskFull NETNS_TEST console_diskfull_in_netns)
target_compile_definitions(test_console_diskfull PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_console_diskfull s2c)
