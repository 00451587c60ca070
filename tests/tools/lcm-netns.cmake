# Where the LCM network-namespace wrapper lives, for tests of the real udpm://
# transport (label `lcm`). tests/CMakeLists.txt includes it; a test binary
# names its suites that need the wrapper:
#
#   s2c_add_test(t SOURCES ... NETNS MyUdpm NETNS_TEST my_udpm_in_netns)
#
# S2C_LCM_NETNS (cache) names the wrapper: the project's own
# tests/tools/lcm-netns by default, or a lab's own; when the named file is
# missing the project's is used.
# udpm:// is never used outside this wrapper on development machines.
# Idempotent: include it from as many folders as need it.

set(S2C_LCM_NETNS "${PROJECT_SOURCE_DIR}/tests/tools/lcm-netns" CACHE FILEPATH
    "Wrapper that runs a command in a private network namespace with multicast on loopback")
if(EXISTS "${S2C_LCM_NETNS}")
  set(S2C_LCM_NETNS_EXE "${S2C_LCM_NETNS}")
else()
  set(S2C_LCM_NETNS_EXE "${PROJECT_SOURCE_DIR}/tests/tools/lcm-netns")
endif()
