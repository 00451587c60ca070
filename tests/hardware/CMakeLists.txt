# hardware/go2: CRC, generated type layout, joint mapping, the driver's logic
# (injected clock), and the DDS path end to end. The DDS tests skip outside
# a loopback-only network namespace; the `lcm`-labelled entries run the same
# binaries inside tests/tools/lcm-netns (or ../shared/tools/lcm-netns), where
# Cyclone is restricted to `lo`.
include(${PROJECT_SOURCE_DIR}/tests/tools/lcm-netns.cmake)

s2c_add_test(test_hardware
  SOURCES test_go2_crc.cpp test_go2_layout.cpp test_go2_joint_map.cpp test_go2_bridge_core.cpp
          test_go2_dds.cpp
  LIBS s2c_hardware)

add_test(NAME hardware_dds_in_netns
         COMMAND ${S2C_LCM_NETNS_EXE} -- $<TARGET_FILE:test_hardware> --gtest_filter=Go2Dds.*)
set_tests_properties(hardware_dds_in_netns PROPERTIES LABELS lcm TIMEOUT 180
                     ENVIRONMENT S2C_REQUIRE_NETNS=1)

# `s2c go2-bridge` / `s2c go2-sim-port` as processes: bad input (anywhere),
# and the multi-process DDS + udpm:// path (inside the wrapper).
s2c_add_test(test_hardware_cli SOURCES test_go2_cli.cpp LIBS s2c_comm LABELS e2e)
target_compile_definitions(test_hardware_cli PRIVATE S2C_EXE="$<TARGET_FILE:s2c>")
add_dependencies(test_hardware_cli s2c)
add_test(NAME hardware_cli_in_netns
         COMMAND ${S2C_LCM_NETNS_EXE} -- $<TARGET_FILE:test_hardware_cli> --gtest_filter=Go2CliNetns.*)
set_tests_properties(hardware_cli_in_netns PROPERTIES LABELS lcm TIMEOUT 180
                     ENVIRONMENT S2C_REQUIRE_NETNS=1)

# Hook for the console's full round over the hardware path (console ->
# ROBOT_CMD -> go2-bridge -> DDS -> `s2c twin --dds`): add it here as
# another Go2CliNetns.* case once the twin serves DDS (hardware/go2/
# dds_robot_port.h, docs/HARDWARE.md "The twin speaks DDS too").
