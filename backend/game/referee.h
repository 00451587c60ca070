// The safety-critical Markov game of the paper, as pure functions and one
// small stateful referee:
//   solo margin g^i            = min(boundary distance, fall margin)
//   coupled margin g^{i,c}     = hull signed distance, fault-attributed
//   total margin g_tot^i       = min(g^i, g^{i,c});  failure set F^i = {g_tot^i < 0}
//   adjudication map           = the unique player at fault in F^0 u F^1
//   augmented reward r-bar     = +-rho on a violation, +-1 on a touchdown, 0 else;
//                                player i receives sigma^i * r-bar (zero-sum).
// Margin sign convention: g >= 0 safe, g < 0 violation.
#pragma once

#include <array>
#include <string>

#include "backend/game/geometry.h"
#include "backend/game/rules.h"

namespace s2c::game {

// What the referee needs to know of one player, from any source (simulation,
// trackers and robot state on hardware).
struct PlayerState {
  Vec2 pos;              // base (trunk centre) position, world frame (m)
  double yaw = 0;        // heading (rad)
  Vec2 vel;              // world-frame planar velocity (m/s)
  double yaw_rate = 0;   // rad/s
  double cos_tilt = 1;   // cosine of the angle between body z and world z
  double height = 0.3;   // trunk centre height above ground (m)
  bool can_fall = true;  // false for rigid planar bodies: no fall margin (it would only cap g)
  Hull hull;             // footprint used for contact and the coupled margin
  PlacedHull placed() const { return {hull, pos, yaw}; }
};

enum class Cause { None = 0, Touchdown, Contact, Fell, OutOfBounds, TimeOut, Draw };
const char* cause_name(Cause c);  // "touchdown", "contact", "fell", "out_of_bounds", "time_out", "draw"

struct SoloMargins {
  double boundary = 0;  // trunk centre's distance to the field boundary (> 0 inside)
  double fall = 0;      // min(cos tilt - cos max_tilt, height - min_height)
  double solo() const { return boundary < fall ? boundary : fall; }
};

SoloMargins solo_margins(const Rules& r, const PlayerState& p);

// Player `self`'s velocity component toward `other` (m/s, > 0 closing in).
double closing_speed(const PlayerState& self, const PlayerState& other);

// Fault for a contact given the EMAs of the step before: EMA_0 >= EMA_1 means
// player 0 initiated (ties go against player 0).
int contact_initiator(const std::array<double, 2>& ema_before);

// Fault-attributed coupled margin of `player`: the hull distance, except that
// during a contact the player who did not initiate it is not in violation (0).
double coupled_margin(double hull_distance, int player, int initiator);

struct Verdict {
  bool terminal = false;
  int winner = -1;           // 0 or 1; -1: draw or not terminal
  int fault = -1;            // the player at fault for a violation; -1 none
  Cause cause = Cause::None;
  // The episode was cut by a horizon that is not part of the game (stage-1
  // episodes); a game's own time out is a terminal outcome, never truncated.
  bool truncated = false;
  double reward0 = 0;        // r-bar: player 0's reward; player 1 receives -reward0
};

// The adjudication map for one step, given both players' margins and goals.
// Violations are adjudicated before touchdowns; when both players are in their
// failure sets, a contact's initiator is at fault, else the one with the lower
// total margin (ties: player 0).
struct StepMargins {
  std::array<SoloMargins, 2> solo;
  double hull_distance = 0;
  std::array<double, 2> coupled{};
  std::array<double, 2> total{};
  std::array<bool, 2> violated{};   // g_tot < 0: the cost signal of the safe-RL baselines
  int contact_initiator = -1;       // -1: no contact this step
};
Verdict adjudicate(const Rules& r, const StepMargins& m, const std::array<bool, 2>& crossed,
                   bool time_up);

struct StepReport {
  StepMargins margins;
  // Closing-speed EMAs the fault of this step was decided with (those of the
  // step before: the referee's timing; the stage-1 margin reads these too).
  std::array<double, 2> ema_before{};
  std::array<double, 2> ema{};            // closing-speed EMAs after this step (decide the next one)
  std::array<double, 2> closing{};        // raw closing speeds this step
  Verdict verdict;
  std::array<double, 2> reward() const { return {verdict.reward0, -verdict.reward0}; }
};

// Stateful per-episode referee: keeps the closing-speed EMAs and the step count.
class Referee {
 public:
  explicit Referee(const Rules& r) : rules_(r), beta_(r.ema_beta()) {}
  void reset() {
    ema_ = {0, 0};
    steps_ = 0;
  }
  // Call once per control step with the players' states after the step.
  StepReport step(const PlayerState& p0, const PlayerState& p1);
  // Margins of a state without advancing the referee (observations, telemetry).
  StepMargins margins(const PlayerState& p0, const PlayerState& p1) const;
  // The same with given fault EMAs (a report's ema_before: restored games).
  StepMargins margins(const PlayerState& p0, const PlayerState& p1,
                      const std::array<double, 2>& ema_before) const;
  // The EMAs a step on this state would leave (the values that decide the
  // fault of the step after it), without advancing the referee: step() uses
  // it, and so do observations built before the referee steps (the console).
  std::array<double, 2> ema_after(const PlayerState& p0, const PlayerState& p1) const;
  int steps() const { return steps_; }
  // The current EMAs: they decide the fault of the next step.
  const std::array<double, 2>& ema() const { return ema_; }
  void set_ema(const std::array<double, 2>& e) { ema_ = e; }
  // Starts the clock at `steps` (staggered episode starts in training).
  void set_steps(int steps) { steps_ = steps; }
  // Resumes an episode from a snapshot.
  void restore(const std::array<double, 2>& ema, int steps) {
    ema_ = ema;
    steps_ = steps;
  }
  const Rules& rules() const { return rules_; }

 private:
  Rules rules_;
  double beta_;
  std::array<double, 2> ema_{0, 0};
  int steps_ = 0;
};

}  // namespace s2c::game
