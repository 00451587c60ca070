# hardware/go2: CRC, generated type layout, joint mapping, the driver's logic
# (injected clock), and the DDS path end to end. The DDS tests skip outside
# a loopback-only network namespace; the `lcm`-labelled entries run the same
# binaries inside tests/tools/lcm-netns, where
# Cyclone is restricted to `lo`.
s2c_add_test(test_hardware
  SOURCES test_go2_crc.cpp test_go2_layout.cpp test_go2_joint_map.cpp test_go2_bridge_core.cpp
          test_go2_dds.cpp
  LIBS s2c_hardware NETNS Go2Dds NETNS_TEST hardware_dds_in_netns)

# `s2c go2-bridge` / `s2c go2-sim-port` as processes: bad input (anywhere),
# and the multi-process DDS + udpm:// path (inside the wrapper).
s2c_add_test(test_hardware_cli SOURCES test_go2_cli.cpp LIBS s2c_comm LABELS e2e
             NETNS Go2CliNetns NETNS_TEST hardware_cli_in_netns)
target_compile_definitions(test_hardware_cli PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_hardware_cli s2c)

# Sport mode (`go2-bridge --mode sport`, `twin --dds --sport`): the driver's
# logic and the twin's service anywhere; bridge + twin over real DDS inside
# the wrapper (label `lcm`).
s2c_add_test(test_sport SOURCES test_sport_core.cpp test_sport_dds.cpp LIBS s2c_hardware s2c_training
             NETNS SportDds NETNS_TEST sport_dds_in_netns)

# The twin's default human plays: default twin rounds (asymmetric, headless,
# memq://) last and never end by the human's fault (s2c as a process).
s2c_add_test(test_twin_human SOURCES test_twin_human.cpp LABELS e2e)
target_compile_definitions(test_twin_human PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_twin_human s2c)

# Hook for the console's full round over the hardware path (console ->
# ROBOT_CMD -> go2-bridge -> DDS -> `s2c twin --dds`): add it here as
# another Go2CliNetns.* case once the twin serves DDS (hardware/go2/
# dds_robot_port.h, docs/HARDWARE.md "The twin speaks DDS too").
