// `s2c go2-bridge --mode sport` as a class: the console's velocity commands
// through the Go2's own locomotion service.
//
//   ROBOT_CMD (MODE_VELOCITY, 50 Hz) --> SportCore (stand up, watchdogs,
//       limits, stale/e-stop -> StopMove then Damp) --> rt/api/sport/request
//   rt/sportmodestate --> ROBOT_STATE (at most state_hz)
//   rt/api/sport/response: counted (error codes printed, at most every 5 s)
//
// ROBOT_STATE in sport mode has no joints (the service does not publish
// them): the IMU (quaternion, gyroscope, accelerometer), foot forces, and in
// dq[0..2] the service's own body-frame velocity estimate (forward, lateral,
// m/s) and yaw rate (rad/s), mirroring MODE_VELOCITY's use of dq[0..2], so a
// round's log holds command and response side by side (docs/HARDWARE.md,
// "Identifying the velocity response").
//
//   go2::SportBridge bridge(opts, cfg.go2_bridge, bus);
//   if (!bridge.wait_for_state(stop)) ...;   // refuse: no rt/sportmodestate
//   bridge.run(stop);                        // until stop; then StopMove, Damp
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>

#include "backend/base/text.h"
#include "backend/comm/bus.h"
#include "hardware/go2/bridge.h"
#include "hardware/go2/sport_core.h"
#include "hardware/go2/sport_dds.h"

namespace s2c::go2 {

struct SportBridgeReport {
  SportStats core;
  SportMode mode = SportMode::idle;
  SportStopCause cause = SportStopCause::none;
  int64_t calls_sent = 0;        // requests written (0 in a dry run)
  int64_t calls_printed = 0;     // dry run
  int64_t write_failures = 0;
  int64_t replies = 0;           // responses received
  int64_t reply_errors = 0;      // responses with a nonzero code
  int64_t states_received = 0;
  int64_t states_published = 0;  // ROBOT_STATE messages
  int64_t overruns = 0;
};

// ROBOT_STATE from a sportmodestate sample (see the file comment).
s2c_lcm::robot_state_t robot_state_from_sport(const SportModeState& s, int64_t utime, int8_t mode);

class SportBridge {
 public:
  // Throws InputError for a bad interface, domain or config. `o.dry_run`:
  // print the calls (to run()'s `dry_out`), never create a request writer.
  SportBridge(const Go2BridgeOptions& o, const Go2BridgeConfig& cfg, comm::Bus& bus);
  ~SportBridge();
  SportBridge(const SportBridge&) = delete;
  SportBridge& operator=(const SportBridge&) = delete;

  // Waits up to startup_wait_s for the first rt/sportmodestate.
  bool wait_for_state(const std::atomic<bool>& stop);
  // Until `stop` (or duration_s); then StopMove and Damp (if it had commanded
  // anything) before returning.
  void run(const std::atomic<bool>& stop, std::FILE* dry_out = stdout);

  SportBridgeReport report() const;  // any thread
  int listeners() const;             // request readers matched

 private:
  void take_states(int64_t now_us);
  void one_tick(int64_t now_us, std::FILE* dry_out);

  Go2BridgeOptions opt_;
  Go2BridgeConfig cfg_;
  comm::Bus& bus_;
  comm::Bus::SubscriptionId sub_ = 0;
  mutable std::mutex core_mu_;
  SportCore core_;
  std::unique_ptr<SportClientPort> port_;
  int64_t last_state_pub_us_ = -1;
  LineThrottle reply_lines_{1, 5'000'000};
  mutable std::mutex mu_;
  SportBridgeReport report_;
};

}  // namespace s2c::go2
