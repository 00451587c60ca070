// The Go2 driver's logic, with no I/O and no clock of its own (time is passed
// in, microseconds on any monotonic clock), so every rule is testable:
//
//   Go2BridgeCore core(cfg, go2_model_limits(sim, rules));
//   core.on_lowstate(frame, now);           // every rt/lowstate (false: dropped)
//   core.on_command(robot_cmd, now, wall);  // every ROBOT_CMD (false: refused)
//   if (auto frame = core.tick(now)) ...;   // every 2 ms: the joints to send
//
// Hostile input. A rt/lowstate frame whose head is not FE EF or whose CRC is
// wrong (check_lowstate), or whose joints are not finite, is dropped and
// counted: it neither moves the measured pose nor feeds the state watchdog.
// A motion ROBOT_CMD (position, stand up, sit down) is refused and counted
// when its seq is not greater than the last accepted command's while that
// command is still fresh (within cmd_timeout_s: a console restarted after a
// longer silence starts its seq again), or when its utime (wall clock, us) is
// older than cmd_max_age_s or ahead by more than cmd_max_future_s at arrival.
// MODE_DAMPING and MODE_STOP are never refused for their seq or utime (they
// can only make the robot safer); an older seq does not move last_seq.
// A refused command changes nothing: the driver keeps what it was doing, and
// the command watchdog keeps running.
//
// Modes (robot_cmd_t.mode asks for them):
//   damping     kp 0, kd damping_kd, q = measured. At start (no command yet),
//               on MODE_DAMPING, and whenever a watchdog trips: no accepted
//               ROBOT_CMD for cmd_timeout_s, or no rt/lowstate for
//               state_timeout_s.
//   stopped     MODE_STOP: damping, latched. MODE_POSITION is refused until a
//               MODE_STAND_UP or MODE_SIT_DOWN (a deliberate operator action).
//   stand_up    MODE_STAND_UP: from the current output (or the measured pose)
//               linearly to stand_pose in stand_up_s, kp ramping to stand_kp;
//               then stand_hold. Repeats of MODE_STAND_UP do not restart it.
//   sit_down    MODE_SIT_DOWN: the same towards sit_pose / sit_kp; then sit_hold.
//   position    MODE_POSITION: the command's targets and gains, reached by a
//               linear ramp over interp_s (or at once with interpolate: false)
//               and held until the next command. With position_requires_stand,
//               only after a completed stand-up since the last damping/stop.
// Every frame, whatever the mode: q clamped to the model's soft limits; kp,
// kd, dq, tau_ff clamped to the configured limits; and q pulled toward the
// measured position so that |tau_ff + kp (q - q_meas)| <= tau_max (the
// smaller of the config's and the model's motor limit).
#pragma once

#include <cstdint>
#include <optional>

#include "backend/comm/messages.h"
#include "hardware/go2/config.h"
#include "hardware/go2/frames.h"
#include "hardware/go2/limits.h"

namespace s2c::go2 {

enum class BridgeMode { damping, stopped, stand_up, stand_hold, sit_down, sit_hold, position };
const char* mode_name(BridgeMode m);

// Why the driver is (or last went) in damping.
enum class DampingCause { startup, commanded, cmd_timeout, state_timeout, shutdown };
const char* cause_name(DampingCause c);

struct BridgeStats {
  int64_t frames = 0;               // frames produced by tick()
  int64_t commands_accepted = 0;
  int64_t refused_invalid = 0;      // unknown mode or a non-finite value
  int64_t refused_not_standing = 0; // MODE_POSITION before a completed stand-up
  int64_t refused_stopped = 0;      // MODE_POSITION while stopped
  int64_t refused_no_state = 0;     // a motion mode while rt/lowstate is stale
  int64_t refused_out_of_order = 0; // motion ROBOT_CMD whose seq is not newer than the last accepted
  int64_t refused_stale = 0;        // motion ROBOT_CMD whose utime is too old or too far ahead
  int64_t lowstate_bad_header = 0;  // rt/lowstate frames dropped: head not FE EF
  int64_t lowstate_bad_crc = 0;     // rt/lowstate frames dropped: CRC mismatch
  int64_t lowstate_nonfinite = 0;   // rt/lowstate frames dropped: a NaN/Inf joint value
  int64_t cmd_timeouts = 0;         // watchdog trips: ROBOT_CMD silent
  int64_t state_timeouts = 0;       // watchdog trips: rt/lowstate silent
  int64_t clamped_q = 0;            // joint targets moved by the soft or torque limits
  int64_t clamped_other = 0;        // gains, velocity targets or feed-forward torques clamped
  int64_t last_seq = -1;            // seq of the last accepted command
  int64_t refused() const {
    return refused_invalid + refused_not_standing + refused_stopped + refused_no_state +
           refused_out_of_order + refused_stale;
  }
  int64_t lowstate_dropped() const { return lowstate_bad_header + lowstate_bad_crc + lowstate_nonfinite; }
};

class Go2BridgeCore {
 public:
  // Throws InputError when the config does not fit together (see Go2BridgeConfig::validate).
  Go2BridgeCore(const Go2BridgeConfig& cfg, const Go2Limits& model);

  // A rt/lowstate frame: checked (head, CRC when check_lowstate), then its
  // joints go to on_state. False when dropped (counted in stats()).
  bool on_lowstate(const LowState& frame, int64_t now_us);
  // A measured state (model order). False (counted) for a non-finite value.
  bool on_state(const Joints& q, const Joints& dq, int64_t now_us);
  bool has_state() const { return state_us_ >= 0; }

  // A ROBOT_CMD. Returns false when refused (counted in stats()); only an
  // accepted command refreshes the command watchdog. `wall_us`: the driver's
  // wall clock at arrival (us since the epoch, like robot_cmd_t.utime);
  // without it the utime check is skipped (the seq check still applies).
  bool on_command(const s2c_lcm::robot_cmd_t& cmd, int64_t now_us,
                  std::optional<int64_t> wall_us = std::nullopt);

  // The frame to send now; nullopt while no rt/lowstate has ever arrived
  // (the driver sends nothing before it knows where the joints are).
  std::optional<JointCommand> tick(int64_t now_us);

  // Damping from now on, whatever arrives (used on exit).
  void shutdown();

  BridgeMode mode() const { return mode_; }
  DampingCause damping_cause() const { return cause_; }
  bool standing() const { return stood_; }
  // robot_state_t.mode: 0 normal, 1 damping, 2 emergency stopped.
  int8_t robot_state_mode() const;
  const BridgeStats& stats() const { return stats_; }
  // The limits in force: model soft limits, min(config, model) torques.
  const Go2Limits& limits() const { return lim_; }

 private:
  struct Ramp {
    Joints q0{}, q1{}, kp0{}, kp1{}, kd0{}, kd1{};
    int64_t t0 = 0, dur = 0;
  };
  void enter_damping(DampingCause why);
  void start_ramp(BridgeMode m, const Joints& q1, const Joints& kp1, const Joints& kd1,
                  bool from_rest_gains, double kp_rest, double seconds, int64_t now_us);
  Joints current_q() const;  // what was last sent, else the measured pose
  double alpha(int64_t now_us) const;
  void apply_limits(JointCommand& c);
  bool state_fresh(int64_t now_us) const;
  Joints per_leg(const std::vector<double>& triple) const;
  static Joints uniform(double v);

  Go2BridgeConfig cfg_;
  Go2Limits lim_;
  BridgeMode mode_ = BridgeMode::damping;
  DampingCause cause_ = DampingCause::startup;
  bool stood_ = false, shut_ = false;
  Joints meas_q_{}, meas_dq_{};
  int64_t state_us_ = -1, cmd_us_ = -1;
  int64_t last_seq_ = 0;
  bool any_seq_ = false;  // a command has been accepted (last_seq_ is meaningful)
  Ramp ramp_;
  JointCommand cmd_{};  // position mode: the command's dq, kp, kd, tau (q ramps)
  std::optional<JointCommand> last_out_;
  BridgeStats stats_;
};

}  // namespace s2c::go2
