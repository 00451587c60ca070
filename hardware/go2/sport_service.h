// The robot's side of sport mode, for a simulated robot (the twin's
// `--sport`): answers the sport calls as the Go2's service does (as far as
// s2c uses them), keeps its mode, and turns Move into the body velocity a
// simulated body should follow now — a first-order lag (time constant
// tau_s) behind a dead time (latency_s), the shape a real robot's response
// is identified with (docs/HARDWARE.md, "Identifying the velocity response").
//
//   go2::SportService svc({.latency_s = 0.1, .tau_s = 0.15});
//   for (const SportCall& c : port.poll()) if (auto code = svc.on_call(c, t)) port.respond(c, *code);
//   SportVelocity v = svc.velocity(t);   // body frame; the body follows it
//   state.mode = svc.mode_code();
//
// What drives the body is the caller's: today the twin's planar stand-in
// (the Go2's hull and velocity limits); a learned walker can take the same
// velocity (set latency_s = tau_s = 0 and let the walker's own response be
// the robot's).
//
// Calls: Damp -> damped (velocity 0 at once); StandUp -> locked stand;
// BalanceStand -> balance stand (Move obeyed from here); StopMove -> target 0
// (through the lag); StandDown -> lying; Move {"x","y","z"} -> new target;
// RecoveryStand -> like StandUp. Move outside a balance stand, or with bad
// arguments, is ignored and counted; an unknown api id answers code 3203.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "hardware/go2/sport_types.h"

namespace s2c::go2 {

struct SportServiceParams {
  double latency_s = 0.1;  // dead time from a call to the response
  double tau_s = 0.15;     // first-order time constant of the velocity response
};

// sportmodestate.mode values the service reports (Unitree's numbering).
namespace sport_mode_code {
inline constexpr uint8_t kBalanceStand = 1;
inline constexpr uint8_t kLocomotion = 3;
inline constexpr uint8_t kLying = 5;
inline constexpr uint8_t kLockedStand = 6;
inline constexpr uint8_t kDamping = 7;
}  // namespace sport_mode_code

inline constexpr int32_t kSportCodeUnknownApi = 3203;

struct SportServiceStats {
  int64_t calls = 0;
  int64_t moves = 0;
  int64_t moves_ignored = 0;  // outside a balance stand, or bad arguments
  int64_t unknown = 0;
};

class SportService {
 public:
  explicit SportService(const SportServiceParams& p = {});

  // One call at time `t_s` (seconds, any clock that also drives velocity()).
  // Returns the response code (0 ok), or nullopt for a noreply call.
  std::optional<int32_t> on_call(const SportCall& c, double t_s);
  // The body-frame velocity the body should have at `t_s` (advances the lag).
  SportVelocity velocity(double t_s);
  // The velocity the last accepted Move asked for (0 after StopMove/Damp).
  const SportVelocity& target() const { return target_; }

  bool standing() const;          // locked stand, balance stand or walking
  uint8_t mode_code() const;      // sportmodestate.mode
  const SportServiceStats& stats() const { return stats_; }
  // Every call received, in order (tests assert the safety sequence with it).
  const std::vector<SportCall>& received() const { return received_; }

 private:
  void set_target(const SportVelocity& v, double t_s);

  SportServiceParams p_;
  enum class State { damped, locked, balance, lying } state_ = State::damped;
  SportVelocity target_, v_;
  std::deque<std::pair<double, SportVelocity>> queue_;  // (time it takes effect, target)
  SportVelocity effective_;  // the target in effect after the dead time
  double t_ = -1;
  SportServiceStats stats_;
  std::vector<SportCall> received_;
};

}  // namespace s2c::go2
