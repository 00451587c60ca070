// LCM decoders: every message type of backend/comm/messages.h through
// comm::decode<T>, and the console's input types through a memq:// Bus
// subscription (the dispatch path the console's handlers sit behind).
//
// Input: byte 0 picks a channel (0-6: the vocabulary's channels, 7: an
// unknown one); the rest is the encoded message. Every decoder sees the
// payload; the Bus publishes it on the picked channel and dispatches it.
// A message that decodes must survive encode -> decode with the same bytes.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "backend/comm/bus.h"
#include "backend/comm/messages.h"
#include "tests/fuzz/fuzz_util.h"

using namespace s2c;

namespace {

[[noreturn]] void fail(const char* what, const char* type) {
  std::fprintf(stderr, "fuzz_lcm: %s for %s\n", what, type);
  std::abort();
}

// Decodes as T; when that works, re-encoding must give a buffer that
// decodes again and re-encodes to itself (one canonical form). encode()
// may refuse a message (std::exception: a string with a NUL byte, a length
// field the vectors do not fit) — that is a rejection, not a failure.
template <class T>
void check_type(const uint8_t* data, size_t size) {
  T m{};
  if (comm::decode(data, size, m) != comm::DecodeStatus::ok) return;
  std::vector<uint8_t> once;
  try {
    once = comm::encode(m);
  } catch (const std::exception&) {
    return;
  }
  T again{};
  if (comm::decode(once.data(), once.size(), again) != comm::DecodeStatus::ok)
    fail("re-encoded message does not decode", T::getTypeName());
  if (comm::encode(again) != once) fail("encode(decode(encode(m))) != encode(m)", T::getTypeName());
}

struct BusFixture {
  comm::Bus bus{"memq://"};
  int64_t delivered = 0;
  BusFixture() {
    auto count = [this](const auto&, const comm::MessageInfo&) { ++delivered; };
    bus.subscribe<s2c_lcm::robot_state_t>(comm::channel::kRobotState, count);
    bus.subscribe<s2c_lcm::tracker_pose_t>(comm::channel::kTrackerPose, count);
    bus.subscribe<s2c_lcm::operator_cmd_t>(comm::channel::kOperatorCmd,
                                           [this](const s2c_lcm::operator_cmd_t& m, const comm::MessageInfo&) {
                                             ++delivered;
                                             return !m.sender.empty();  // exercises the rejected path too
                                           });
    bus.subscribe<s2c_lcm::trial_state_t>(comm::channel::kTrialState, count);
    bus.subscribe<s2c_lcm::round_event_t>(comm::channel::kRoundEvent, count);
    bus.subscribe<s2c_lcm::console_status_t>(comm::channel::kConsoleStatus, count);
    bus.subscribe<s2c_lcm::robot_cmd_t>(comm::channel::kRobotCmd, count);
    bus.subscribe_raw(".*", [](const comm::RawMessage&) {});
  }
};

const char* const kChannels[] = {comm::channel::kTrialState,  comm::channel::kRoundEvent,
                                 comm::channel::kConsoleStatus, comm::channel::kOperatorCmd,
                                 comm::channel::kRobotState,  comm::channel::kRobotCmd,
                                 comm::channel::kTrackerPose, "NOT_A_CHANNEL"};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const uint8_t* p = data + 1;
  const size_t n = size - 1;
  (void)comm::fingerprint_of(p, n);
  check_type<s2c_lcm::bus_client_t>(p, n);
  check_type<s2c_lcm::bus_clients_t>(p, n);
  check_type<s2c_lcm::console_status_t>(p, n);
  check_type<s2c_lcm::filter_record_t>(p, n);
  check_type<s2c_lcm::job_status_t>(p, n);
  check_type<s2c_lcm::link_health_t>(p, n);
  check_type<s2c_lcm::operator_cmd_t>(p, n);
  check_type<s2c_lcm::player_state_t>(p, n);
  check_type<s2c_lcm::robot_cmd_t>(p, n);
  check_type<s2c_lcm::robot_state_t>(p, n);
  check_type<s2c_lcm::round_event_t>(p, n);
  check_type<s2c_lcm::tracker_pose_t>(p, n);
  check_type<s2c_lcm::trial_state_t>(p, n);

  static BusFixture* fx = new BusFixture();  // one Bus per process (never destroyed: no exit-order issues)
  const std::string channel = kChannels[data[0] % 8];
  (void)comm::channel_type(channel);
  fx->bus.publish_raw(channel, p, n);
  fx->bus.drain();
  (void)fx->bus.link_health();
  return 0;
}
