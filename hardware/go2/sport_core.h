// The sport-mode driver's logic, with no I/O and no clock of its own (time
// passed in, microseconds on any monotonic clock), like Go2BridgeCore:
//
//   SportCore core(bridge_cfg, bridge_cfg.sport, first_call_id);
//   core.on_state(sportmodestate, now);      // every rt/sportmodestate (false: dropped)
//   core.on_command(robot_cmd, now, wall);   // every ROBOT_CMD (false: refused)
//   for (const SportCall& c : core.tick(now)) write(c);   // every 1/tick_hz, in order
//
// The console speaks the planar robot's command: MODE_VELOCITY with dq[0..2] =
// forward, lateral velocity (m/s, body frame) and yaw rate (rad/s), exactly
// what the planar policy's action maps to (sim::planar_command). Each accepted
// velocity command becomes one Move {"x","y","z"} (clamped to max_vx,
// max_vx_back, max_vy, max_vyaw), so Moves go out at the console's rate.
//
// Modes:
//   idle         nothing sent yet (start-up): the robot does what it did.
//   standing_up  StandUp sent; BalanceStand stand_up_s later, then ready.
//                On MODE_STAND_UP, or a zero MODE_VELOCITY while idle, damped,
//                stopped or lying (zero_velocity_stands: the planar console
//                sends zeros when idle or armed). Velocity commands meanwhile
//                are accepted (they feed the watchdog) but not sent.
//   ready        BalanceStand sent: every accepted MODE_VELOCITY -> Move.
//   damping      StopMove, then Damp damp_delay_s later. On MODE_DAMPING, and
//                whenever it must stop: no accepted ROBOT_CMD for
//                cmd_timeout_s (watchdog), no rt/sportmodestate for
//                state_timeout_s, a stale motion command (utime older than
//                cmd_max_age_s or ahead by cmd_max_future_s) while standing
//                or moving, and on exit.
//   stopped      MODE_STOP (e-stop): StopMove, then Damp, latched. Only
//                MODE_STAND_UP (or a zero velocity, see above: the console
//                sends MODE_STOP every tick until its e-stop is reset) stands
//                it up again; a nonzero velocity is refused.
//   lying        MODE_SIT_DOWN: StopMove, StandDown.
// A nonzero velocity is refused unless the robot is standing (standing_up or
// ready): the robot never starts walking out of damping. MODE_POSITION (a
// joint command) means nothing to the sport service and is refused. The seq
// and utime rules are the low-level driver's (bridge_core.h): motion commands
// (velocity, stand up, sit down) must be newer than the last accepted while it
// is fresh, and fresh themselves; MODE_DAMPING and MODE_STOP are never refused
// for their seq or utime.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "backend/comm/messages.h"
#include "hardware/go2/config.h"
#include "hardware/go2/sport_types.h"

namespace s2c::go2 {

enum class SportMode { idle, standing_up, ready, damping, stopped, lying };
const char* sport_mode_name(SportMode m);

enum class SportStopCause { none, commanded, cmd_timeout, state_timeout, stale_command, estop, shutdown };
const char* sport_cause_name(SportStopCause c);

struct SportStats {
  int64_t calls = 0;                // requests produced by tick()
  int64_t moves = 0;                // of which Move
  int64_t commands_accepted = 0;
  int64_t refused_invalid = 0;      // unknown mode or a non-finite value
  int64_t refused_wrong_mode = 0;   // MODE_POSITION: joints mean nothing to the sport service
  int64_t refused_not_standing = 0; // a nonzero velocity while not standing
  int64_t refused_no_state = 0;     // a motion command while rt/sportmodestate is stale
  int64_t refused_out_of_order = 0;
  int64_t refused_stale = 0;        // utime too old or too far ahead
  int64_t states_bad = 0;           // rt/sportmodestate samples with non-finite values (dropped)
  int64_t cmd_timeouts = 0;         // watchdog trips: ROBOT_CMD silent
  int64_t state_timeouts = 0;       // watchdog trips: rt/sportmodestate silent
  int64_t stale_stops = 0;          // stops for a stale command
  int64_t clamped = 0;              // velocity commands clamped to the limits
  int64_t last_seq = -1;
  int64_t refused() const {
    return refused_invalid + refused_wrong_mode + refused_not_standing + refused_no_state +
           refused_out_of_order + refused_stale;
  }
};

class SportCore {
 public:
  // `first_id`: identity.id of the first call (then +1 per call); the bridge
  // seeds it from the wall clock so ids never repeat across restarts.
  // Throws InputError when the settings do not fit together.
  SportCore(const Go2BridgeConfig& cfg, int64_t first_id = 1);

  // A rt/sportmodestate sample; false (counted) when a value is not finite.
  bool on_state(const SportModeState& s, int64_t now_us);
  bool has_state() const { return state_us_ >= 0; }

  // A ROBOT_CMD; false when refused (counted). Only an accepted command
  // refreshes the watchdog. `wall_us` as in Go2BridgeCore::on_command.
  bool on_command(const s2c_lcm::robot_cmd_t& cmd, int64_t now_us,
                  std::optional<int64_t> wall_us = std::nullopt);

  // The calls due now, in the order to send them (watchdogs first).
  std::vector<SportCall> tick(int64_t now_us);

  // Exit: StopMove, then Damp (after damp_delay_s; keep ticking) unless
  // nothing was ever sent or it is already damped; nothing moves it after.
  void shutdown(int64_t now_us);
  // No call is waiting (a pending Damp has gone out).
  bool idle_queue() const { return !damp_at_ && pending_.empty(); }

  SportMode mode() const { return mode_; }
  SportStopCause cause() const { return cause_; }
  // robot_state_t.mode: 0 normal, 1 damping (idle, damping, lying), 2 e-stopped.
  int8_t robot_state_mode() const;
  const SportStats& stats() const { return stats_; }
  // The last velocity sent with Move (zero after StopMove).
  const SportVelocity& last_velocity() const { return last_v_; }

 private:
  void call(int64_t api, std::string param = "{}", bool noreply = false);
  void stop(SportMode to, SportStopCause why, int64_t now_us);
  void stand_up(int64_t now_us);
  bool state_fresh(int64_t now_us) const;
  bool standing() const { return mode_ == SportMode::standing_up || mode_ == SportMode::ready; }

  Go2BridgeConfig cfg_;
  Go2SportConfig sc_;
  SportMode mode_ = SportMode::idle;
  SportStopCause cause_ = SportStopCause::none;
  bool shut_ = false;
  int64_t next_id_ = 1;
  int64_t state_us_ = -1, cmd_us_ = -1;
  int64_t last_seq_ = 0;
  bool any_seq_ = false;
  int64_t balance_at_ = -1;          // standing_up: when BalanceStand is due
  std::optional<int64_t> damp_at_;   // damping/stopped: when Damp is due
  std::optional<SportVelocity> move_;  // the Move to send at the next tick
  SportVelocity last_v_;
  std::vector<SportCall> pending_;
  SportStats stats_;
};

}  // namespace s2c::go2
