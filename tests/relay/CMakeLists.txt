# backend/comm/relay.h: the tcpq:// server (s2c lcm relay) on loopback, bridged
# to memq:// in-process, with liblcm's own tcpq client and raw sockets.
s2c_add_test(test_relay SOURCES test_relay.cpp LIBS s2c_comm)

# A remote UI (ui::run_ui headless, EGL) and a remote operator over the relay,
# the console and twin in-process on memq:// (tests/console/console_fixtures.h).
s2c_add_test(test_relay_ui SOURCES test_relay_ui.cpp LIBS s2c_ui s2c_console s2c_hardware s2c_sim s2c_training)

# relay_bench: throughput and added latency per client on loopback (not a
# test; docs/BENCHMARKS.md "relay" has the command and the numbers).
add_executable(relay_bench relay_bench.cpp)
target_link_libraries(relay_bench PRIVATE s2c_comm)

# `s2c lcm relay` as a process on loopback (its bus memq://): a tcpq client
# through it, the status lines, bad input. RelayNetns: the console + twin on
# udpm://, the relay and a remote `s2c lcm echo --url tcpq://...` as processes,
# inside tests/tools/lcm-netns (test relay_cli_in_netns, label `lcm`).
s2c_add_test(test_relay_cli SOURCES test_relay_cli.cpp LIBS s2c_comm LABELS e2e
             NETNS RelayNetns NETNS_TEST relay_cli_in_netns)
target_compile_definitions(test_relay_cli PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_relay_cli s2c)
