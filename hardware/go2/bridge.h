// `s2c go2-bridge` as a class: the Go2 low-level driver between the robot's
// DDS topics and the console's LCM messages.
//
//   rt/lowstate --(head + CRC checked, SDK order -> model order)--> ROBOT_STATE   (at most state_hz)
//   ROBOT_CMD (50 Hz) --> Go2BridgeCore (hold/interpolate, watchdogs, limits,
//                         stand/sit) --> rt/lowcmd at command_hz, CRC sealed
//
// The DDS participant is restricted to one interface; the LCM bus is the
// caller's (so a console can share an in-process memq:// bus with it). The
// bridge drains the bus every tick; ROBOT_CMD handled on the bus's own
// receive thread, if the caller started one, is safe too.
//
//   go2::Go2Bridge bridge(opts, cfg.go2_bridge, go2::go2_model_limits(cfg.sim, cfg.game), bus);
//   if (!bridge.wait_for_state(stop)) ...;   // refuse: no rt/lowstate
//   bridge.run(stop);                        // until stop; then damping for exit_damping_s
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>

#include "backend/base/text.h"
#include "backend/comm/bus.h"
#include "hardware/go2/bridge_core.h"
#include "hardware/go2/dds.h"
#include "hardware/go2/unitree_types.h"

namespace s2c::go2 {

struct Go2BridgeOptions {
  DdsOptions dds;
  bool dry_run = false;    // build and print frames, never create a rt/lowcmd writer
  double duration_s = 0;   // > 0: stop after this long (tests, demos)
};

struct BridgeReport {
  BridgeStats core;
  BridgeMode mode = BridgeMode::damping;
  DampingCause cause = DampingCause::startup;
  int64_t frames_sent = 0;        // rt/lowcmd frames written (0 in a dry run)
  int64_t frames_printed = 0;     // dry run: frames printed
  int64_t write_failures = 0;
  int64_t states_received = 0;    // rt/lowstate samples (good or not; core.lowstate_* counts the dropped)
  int64_t states_published = 0;   // ROBOT_STATE messages
  int64_t overruns = 0;           // loop periods that started late by more than one period
};

class Go2Bridge {
 public:
  // Throws InputError for a bad interface, domain or config.
  Go2Bridge(const Go2BridgeOptions& o, const Go2BridgeConfig& cfg, const Go2Limits& limits,
            comm::Bus& bus);
  ~Go2Bridge();
  Go2Bridge(const Go2Bridge&) = delete;
  Go2Bridge& operator=(const Go2Bridge&) = delete;

  // Waits up to startup_wait_s for the first rt/lowstate. False: none came
  // (or `stop` was set) — the driver must not start.
  bool wait_for_state(const std::atomic<bool>& stop);
  // Streams until `stop` is set (or duration_s passed), then damping frames
  // for exit_damping_s. Dry run: frames go to `dry_out` instead of the robot.
  void run(const std::atomic<bool>& stop, std::FILE* dry_out = stdout);

  BridgeReport report() const;  // any thread
  int listeners() const;        // rt/lowcmd readers matched (0 in a dry run)

 private:
  void take_states(int64_t now_us);
  void one_tick(int64_t now_us, std::FILE* dry_out);
  void print_frame(std::FILE* out, const LowCmd& f, BridgeMode mode, int64_t now_us);
  bool has_state() const;

  Go2BridgeOptions opt_;
  Go2BridgeConfig cfg_;
  comm::Bus& bus_;
  comm::Bus::SubscriptionId sub_ = 0;
  mutable std::mutex core_mu_;  // ROBOT_CMD may arrive on the bus's receive thread
  Go2BridgeCore core_;
  std::unique_ptr<DdsParticipant> participant_;
  std::unique_ptr<DdsReader<LowState>> states_;
  std::unique_ptr<DdsWriter<LowCmd>> writer_;
  int64_t start_us_ = 0, last_state_pub_us_ = -1, last_print_us_ = -1;
  LineThrottle drop_lines_{1, 5'000'000};  // "dropping rt/lowstate" at most every 5 s

  mutable std::mutex mu_;  // guards report_
  BridgeReport report_;
};

}  // namespace s2c::go2
