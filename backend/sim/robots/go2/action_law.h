// The go2 joint-increment action law as a pure piece, shared by the simulated
// robot (go2.cpp) and the console, which sends the same joint targets to the
// real robot in ROBOT_CMD. One control step with normalized action u:
//   step   = clamp(increment_scale * u, +-max_step)
//   cand   = clamp(target + step, soft_lo, soft_hi)
//   target = target + smoothing * (cand - target)
// Non-finite action entries count as 0 and the rest are clipped to [-1, 1].
// The soft limits are each joint's MJCF range shrunk about its middle by
// soft_limit (read from a compiled model, so every user sees the same numbers).
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <string>

#include "backend/sim/robots/go2/go2.h"

namespace s2c::sim {

inline constexpr int kGo2Joints = 12;
using Go2Joints = std::array<double, kGo2Joints>;

// The default (standing) pose, model joint order.
Go2Joints go2_default_pose(const Go2Params& p);
// `joint`'s angle in `pose` (model joint order) when it is one of
// go2_joint_names(); false for any other name.
bool go2_standing_joint_angle(const Go2Joints& pose, const std::string& joint, double& angle);

struct Go2ActionLaw {
  double increment_scale = 0.5;
  double max_step = 0.5;
  double smoothing = 0.3;
  Go2Joints soft_lo{}, soft_hi{};
  Go2Joints default_pose{};

  // The next target from the current one and a normalized action (12 values).
  void step(Go2Joints& target, const double* u) const;
};

// Soft limits from the joints PREFIX + go2_joint_names() of a compiled model.
// Throws std::runtime_error when a joint is missing.
Go2ActionLaw go2_action_law(const Go2Params& p, const mjModel* m, const std::string& prefix);

}  // namespace s2c::sim
