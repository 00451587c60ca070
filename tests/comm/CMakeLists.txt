# backend/comm: bus over memq://, malformed/wrong-type rejection, link health,
# HMAC authentication, LCM log files; plus one test of the real udpm://
# transport inside a private network namespace (label `lcm`).
# CommUdpm runs only inside the wrapper, which gives it a network namespace
# whose only interface is loopback.
s2c_add_test(test_comm SOURCES test_bus.cpp test_auth.cpp test_log.cpp test_hostile_text.cpp test_udpm.cpp
             LIBS s2c_comm
             NETNS CommUdpm NETNS_TEST comm_udpm_in_netns)

# Messages as JSON (backend/comm/json.h): round trips, field lists against
# assets/lcmtypes, floats, malformed buffers.
s2c_add_test(test_comm_json SOURCES test_json.cpp LIBS s2c_comm)
target_compile_definitions(test_comm_json PRIVATE S2C_LCMTYPES_DIR="${PROJECT_SOURCE_DIR}/assets/lcmtypes")

# MCAP files (backend/comm/mcap.h): framing, CRCs, summary and indexes read back
# by the test's own reader, an LCM log exported as MCAP.
s2c_add_test(test_comm_mcap SOURCES test_mcap.cpp LIBS s2c_mcap)
