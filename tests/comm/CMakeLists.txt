# backend/comm: bus over memq://, malformed/wrong-type rejection, link health,
# HMAC authentication, LCM log files; plus one test of the real udpm://
# transport inside a private network namespace (label `lcm`).
include(${PROJECT_SOURCE_DIR}/tests/tools/lcm-netns.cmake)

s2c_add_test(test_comm SOURCES test_bus.cpp test_auth.cpp test_log.cpp test_udpm.cpp LIBS s2c_comm)

# The udpm test again, this time where it can run: inside the wrapper, which
# gives it a network namespace whose only interface is loopback.
add_test(NAME comm_udpm_in_netns
         COMMAND ${S2C_LCM_NETNS_EXE} -- $<TARGET_FILE:test_comm> --gtest_filter=CommUdpm.*)
set_tests_properties(comm_udpm_in_netns PROPERTIES LABELS lcm TIMEOUT 120
                     ENVIRONMENT S2C_REQUIRE_NETNS=1)
