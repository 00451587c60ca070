// Where udpm:// and DDS may run in tests: only in a network namespace whose
// sole interface is loopback (tests/tools/lcm-netns, ctest label `lcm`).
// Outside one such a test skips, or fails when S2C_REQUIRE_NETNS=1 says it
// should have been inside. (s2c_add_test's NETNS suites are only registered
// inside the wrapper, so under ctest they never skip.)
#pragma once

#include <gtest/gtest.h>
#include <net/if.h>

#include <cstdlib>
#include <string>

namespace s2c::test {

// The multicast group every udpm:// test uses (ttl 0: never leaves the host).
inline constexpr const char* kUdpmUrl = "udpm://239.255.76.67:7667?ttl=0";

inline bool only_loopback() {
  struct if_nameindex* ifs = if_nameindex();
  if (!ifs) return false;
  bool ok = true;
  for (auto* p = ifs; p->if_index != 0 || p->if_name != nullptr; ++p)
    if (std::string(p->if_name) != "lo") ok = false;
  if_freenameindex(ifs);
  return ok;
}

inline bool netns_required() {
  const char* v = std::getenv("S2C_REQUIRE_NETNS");
  return v && std::string(v) == "1";
}

}  // namespace s2c::test

// First statement of every test that opens udpm:// or DDS.
#define S2C_REQUIRE_LOOPBACK_ONLY()                                                          \
  do {                                                                                       \
    if (!::s2c::test::only_loopback()) {                                                     \
      if (::s2c::test::netns_required())                                                     \
        FAIL() << "S2C_REQUIRE_NETNS=1 but this namespace has real interfaces";              \
      GTEST_SKIP() << "udpm:// and DDS run only inside tests/tools/lcm-netns (ctest -L lcm)"; \
    }                                                                                        \
  } while (0)
