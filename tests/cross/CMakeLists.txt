# The robot's CPU: the deployed decision path (task policy + safety filter)
# built for aarch64 and run under qemu-aarch64 must decide as this build does.
#   filter_check            this build's checker (tests/cross/filter_check.cpp)
#   filter_check_aarch64    the same source and backend libraries cross-built
#                           by tests/cross/aarch64 (ExternalProject, part of `all`)
# Tests (label `cross`):
#   cross_aarch64_filter_go2, cross_aarch64_filter_planar
#       tests/cross/run.sh: random-weight networks at the robot's sizes and
#       recorded states of all three filter modes (made by this build's
#       checker), decided by both checkers, compared state by state
#   cross_compare_detects_difference
#       the comparison fails on a decision file with one state changed
option(S2C_CROSS_TEST "Cross-build the filter checker for aarch64 and compare it under qemu-aarch64" ON)

add_executable(filter_check filter_check.cpp)
target_link_libraries(filter_check PRIVATE s2c_filter s2c_policy)

if(NOT S2C_CROSS_TEST)
  return()
endif()

find_program(S2C_AARCH64_CXX aarch64-linux-gnu-g++)
find_program(S2C_QEMU_AARCH64 qemu-aarch64)
find_file(S2C_AARCH64_OPENSSLCONF openssl/opensslconf.h PATHS /usr/include/aarch64-linux-gnu NO_DEFAULT_PATH)
foreach(need S2C_AARCH64_CXX S2C_QEMU_AARCH64 S2C_AARCH64_OPENSSLCONF)
  if(NOT ${need})
    message(FATAL_ERROR "tests/cross: ${need} not found: run scripts/install-deps.sh (g++-aarch64-linux-gnu, "
                        "qemu-user, libssl-dev:arm64) or configure with -DS2C_CROSS_TEST=OFF")
  endif()
endforeach()

include(ExternalProject)
set(cross_args -DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_SOURCE_DIR}/aarch64-linux-gnu.cmake -DCMAKE_BUILD_TYPE=Release)
if(CMAKE_CXX_COMPILER_LAUNCHER)
  list(APPEND cross_args -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
       -DCMAKE_C_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
endif()
set(cross_bin ${CMAKE_CURRENT_BINARY_DIR}/aarch64)
# BUILD_ALWAYS: the inner build is incremental and sees every change to the
# backend sources (the outer build cannot know its dependencies).
ExternalProject_Add(filter_check_aarch64
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/aarch64
  BINARY_DIR ${cross_bin}
  CMAKE_ARGS ${cross_args}
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  BUILD_BYPRODUCTS ${cross_bin}/filter_check)

# Tolerances (tests/cross/run.sh says why): modes exact; network outputs
# 1e-5 (actions absolute, Q^/V/tau relative); projected actions certified in
# both builds and within 2e-2. State counts keep each test near 10 s of CPU
# on the CI machine (qemu runs a go2 projection about 50 ms); the manual run
# of docs/HARDWARE.md takes 10 000 per robot.
set(S2C_CROSS_STATES_GO2 300 CACHE STRING "recorded go2 states in cross_aarch64_filter_go2")
set(S2C_CROSS_STATES_PLANAR 1200 CACHE STRING "recorded planar states in cross_aarch64_filter_planar")
foreach(robot go2 planar)
  string(TOUPPER ${robot} R)
  add_test(NAME cross_aarch64_filter_${robot}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh $<TARGET_FILE:filter_check> ${cross_bin}/filter_check
                   ${CMAKE_CURRENT_BINARY_DIR}/run-${robot} ${robot} ${S2C_CROSS_STATES_${R}})
  set_tests_properties(cross_aarch64_filter_${robot} PROPERTIES LABELS cross TIMEOUT 300
                       ENVIRONMENT "S2C_QEMU_AARCH64=${S2C_QEMU_AARCH64}")
endforeach()
add_test(NAME cross_compare_detects_difference
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh --self-test $<TARGET_FILE:filter_check>
                 ${CMAKE_CURRENT_BINARY_DIR}/self-test)
set_tests_properties(cross_compare_detects_difference PROPERTIES LABELS cross TIMEOUT 120)
