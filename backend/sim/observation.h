// The two observation layouts, built from Measurements (so the simulation and
// the console share them). Dimensions depend on the robot model.
//
// Policy observation (task policies):
//   [robot policy proprio (P)] [last proposed action (A)]
//   [own x, y, cos yaw, sin yaw, distance to own goal line (0 for a defender),
//    fraction of the episode left] (6)
//   [wall margins +x -x +y -y, unclamped (4)]
//   [opponent block, never blanked (8)]
//   [opponent position in the ego frame (2), opponent's distance to its goal (1)]
//   go2: 30 + 12 + 21 = 63; planar: 3 + 3 + 21 = 27.
// Filter observation (safety critic, fallback, adversary):
//   [robot filter proprio (F)] [previous executed action (A)]
//   [wall margins (4)] [cos yaw, sin yaw (2)]
//   [opponent block, blanked beyond obs.filter_sense_range (8)]
//   [closing-speed EMAs of the ego and the opponent (2): the referee's, the
//    values that decide the fault of the next step; never blanked]
//   go2: 36 + 12 + 16 = 64 (ALGORITHMS.md section 1); planar: 3 + 3 + 16 = 22.
// The stage-1 margin of the next state depends on these EMAs (its contact
// term reads them, as the referee's fault does), so the critic's target is a
// function of the observation and the transition, not of hidden state.
#pragma once

#include <array>
#include <limits>

#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "backend/sim/robot.h"

namespace s2c::sim {

constexpr int kPolicyTaskDim = 6 + 4 + 8 + 3;
constexpr int kFilterTaskDim = 4 + 2 + 8 + 2;

inline int policy_obs_dim(const RobotModel& r) {
  return r.policy_proprio_dim() + r.action_dim() + kPolicyTaskDim;
}
inline int filter_obs_dim(const RobotModel& r) {
  return r.filter_proprio_dim() + r.action_dim() + kFilterTaskDim;
}

struct ObsInput {
  const game::Rules* rules;
  const ObsConfig* cfg;
  const RobotModel* robot;        // the ego's model
  int player;                     // the ego's index
  const Measurement* ego;
  const game::PlayerState* opp;
  const double* action;           // last proposed (policy) or executed (filter) action
  double time_left_frac;          // 1 at the start, 0 at time out
  // The players' signed hull distance if known (Env: the referee's, this
  // step); NaN: computed from the poses.
  double hull_distance = std::numeric_limits<double>::quiet_NaN();
  // Both players' closing-speed EMAs (by player index) that decide the fault
  // of the next referee step: Referee::ema() after the referee stepped on
  // this state, Referee::ema_after() before it. Required by build_filter_obs
  // (std::invalid_argument when null); the policy observation ignores it.
  const std::array<double, 2>* closing_ema = nullptr;
};

void build_policy_obs(const ObsInput& in, float* out);
void build_filter_obs(const ObsInput& in, float* out);

}  // namespace s2c::sim
