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
//   go2: 36 + 12 + 14 = 62 (ALGORITHMS.md section 1); planar: 3 + 3 + 14 = 20.
#pragma once

#include <limits>

#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "backend/sim/robot.h"

namespace s2c::sim {

constexpr int kPolicyTaskDim = 6 + 4 + 8 + 3;
constexpr int kFilterTaskDim = 4 + 2 + 8;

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
};

void build_policy_obs(const ObsInput& in, float* out);
void build_filter_obs(const ObsInput& in, float* out);

}  // namespace s2c::sim
