// The real LCM UDP multicast transport, between two independent LCM
// instances. Runs only inside a private network namespace (tests/tools/
// lcm-netns; ctest label `lcm`): outside one it skips, or fails when
// S2C_REQUIRE_NETNS=1 says it should have been inside. It never sends a
// packet on a namespace with a real network interface.
#include <gtest/gtest.h>
#include <net/if.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "backend/comm/bus.h"
#include "tests/comm/sample_messages.h"

using namespace s2c::comm;
using namespace s2c::comm::testing;

namespace {

const char* kUdpmUrl = "udpm://239.255.76.67:7667?ttl=0";

// True when this process's network namespace has no interface but loopback.
bool only_loopback() {
  struct if_nameindex* ifs = if_nameindex();
  if (!ifs) return false;
  bool ok = true;
  for (auto* p = ifs; p->if_index != 0 || p->if_name != nullptr; ++p)
    if (std::string(p->if_name) != "lo") ok = false;
  if_freenameindex(ifs);
  return ok;
}

bool netns_required() {
  const char* v = std::getenv("S2C_REQUIRE_NETNS");
  return v && std::string(v) == "1";
}

}  // namespace

TEST(CommUdpm, TwoLcmInstancesTalkOverMulticast) {
  if (!only_loopback()) {
    if (netns_required()) FAIL() << "S2C_REQUIRE_NETNS=1 but this namespace has real interfaces";
    GTEST_SKIP() << "udpm:// runs only inside tests/tools/lcm-netns (ctest -L lcm)";
  }
  Bus sender(kUdpmUrl);
  Bus receiver(kUdpmUrl);
  std::vector<s2c_lcm::trial_state_t> got;
  receiver.subscribe<s2c_lcm::trial_state_t>(
      channel::kTrialState,
      [&](const s2c_lcm::trial_state_t& m, const MessageInfo&) { got.push_back(m); });
  auto msg = sample_trial_state();
  // Multicast membership can take a moment: keep sending until one arrives.
  for (int attempt = 0; attempt < 200 && got.empty(); ++attempt) {
    ASSERT_TRUE(sender.publish(channel::kTrialState, msg));
    receiver.handle(50);
  }
  ASSERT_FALSE(got.empty()) << "nothing arrived over " << kUdpmUrl;
  EXPECT_EQ(encode(got.front()), encode(msg));

  // A malformed datagram on the wire is counted, never delivered.
  const uint8_t junk[6] = {1, 2, 3, 4, 5, 6};
  int64_t rejected0 = receiver.channel_stats(channel::kTrialState).rejected_malformed;
  for (int attempt = 0;
       attempt < 200 && receiver.channel_stats(channel::kTrialState).rejected_malformed == rejected0;
       ++attempt) {
    sender.publish_raw(channel::kTrialState, junk, sizeof junk);
    receiver.handle(50);
  }
  EXPECT_GT(receiver.channel_stats(channel::kTrialState).rejected_malformed, rejected0);
  for (const auto& m : got) EXPECT_EQ(encode(m), encode(msg));
}
