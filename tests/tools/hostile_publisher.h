// A bounded hostile peer for live console tests: for a given time and at a
// given rate it publishes, on the console's input channels and on a few
// unknown ones, a mix of what a broken or malicious LCM peer can send —
// garbage and truncated buffers, wrong fingerprints, absurd length fields,
// forged operator commands (wrong session, missing or bad HMAC, replayed
// seq, stale signed commands, NUL bytes, invalid UTF-8, terminal escapes and
// 60 KB strings in every string field), out-of-range robot states, tracker
// poses dated in the future or the past, and large messages on channels
// nobody subscribes to. Nothing it sends is an ESTOP or an accepted
// RESET_ESTOP: a test decides when to e-stop.
//
// Bounded: it stops after `duration_s` or `max_messages`, whichever comes
// first, and it only ever publishes on the Bus URL it is given (memq:// or
// udpm:// inside tests/tools/lcm-netns).
//
//   test::HostilePublisher hp({.url = kUdpmUrl, .duration_s = 30, .rate_hz = 1000});
//   hp.start();  ...  hp.join();
//   for (auto& [kind, n] : hp.counts()) ...
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "backend/comm/auth.h"
#include "backend/comm/bus.h"

namespace s2c::test {

struct HostileOptions {
  std::string url;
  double duration_s = 30;
  double rate_hz = 1000;
  int64_t max_messages = 100000;  // hard bound whatever the rate
  uint64_t seed = 12;
  // The console's key, when the test has one: the publisher then also sends
  // correctly MACed commands the console must still refuse (NUL bytes in a
  // string, a utime an hour old with a fresh seq).
  std::optional<comm::HmacKey> key;
  // Commands from this sender (a genuine operator, e.g. `s2c ctl --sender`)
  // are captured and replayed byte for byte later (replayed seq).
  std::string genuine_sender = "live-op";
};

// Text of a stale (an hour old), correctly signed ANNOTATE of the last round:
// no annotation or event may ever carry it.
inline constexpr const char* kStaleText = "stale-signed-annotation";

class HostilePublisher {
 public:
  explicit HostilePublisher(HostileOptions o);
  ~HostilePublisher();
  HostilePublisher(const HostilePublisher&) = delete;
  HostilePublisher& operator=(const HostilePublisher&) = delete;

  void start();
  void stop();   // asks the thread to end and joins it
  void join();   // waits for the bounded run to end
  bool running() const { return running_.load(); }

  // While set, forged RESET_ESTOPs (wrong session, no or bad HMAC, NUL and
  // escapes in the sender) are mixed in as well.
  void set_estop_window(bool on) { estop_window_.store(on); }

  // Messages sent so far by kind (e.g. "garbage", "forged_cmd", ...).
  std::map<std::string, int64_t> counts() const;
  int64_t total() const { return total_.load(); }
  int64_t bytes() const { return bytes_.load(); }
  double elapsed_s() const { return elapsed_s_.load(); }
  int64_t session() const { return session_.load(); }

 private:
  void loop();
  void send_one(uint64_t r);
  void note(const char* kind, size_t size);

  HostileOptions o_;
  std::unique_ptr<comm::Bus> bus_;   // publishes
  std::unique_ptr<comm::Bus> ears_;  // listens (status, genuine samples and commands)
  std::thread thread_;
  std::atomic<bool> stop_{false}, running_{false}, estop_window_{false};
  std::atomic<int64_t> total_{0}, bytes_{0}, session_{0};
  std::atomic<double> elapsed_s_{0};
  mutable std::mutex mu_;
  std::map<std::string, int64_t> counts_;
  std::vector<std::vector<uint8_t>> genuine_cmds_;   // raw bytes of captured operator commands
  int64_t genuine_max_seq_ = 0;
  std::vector<uint8_t> last_robot_state_, last_robot_pose_, last_human_pose_;
  uint64_t rng_;
  int64_t stale_seq_ = 0;
};

}  // namespace s2c::test
