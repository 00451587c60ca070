// The real LCM UDP multicast transport, between two independent LCM
// instances. Runs only inside a private network namespace (tests/tools/
// lcm-netns; ctest label `lcm`): outside one it skips, or fails when
// S2C_REQUIRE_NETNS=1 says it should have been inside. It never sends a
// packet on a namespace with a real network interface.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "backend/comm/bus.h"
#include "tests/comm/sample_messages.h"
#include "tests/tools/netns.h"

using namespace s2c::comm;
using namespace s2c::comm::testing;

using s2c::test::kUdpmUrl;

TEST(CommUdpm, TwoLcmInstancesTalkOverMulticast) {
  S2C_REQUIRE_LOOPBACK_ONLY();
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
