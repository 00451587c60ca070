// go2: a Go2-class quadruped (12 joints, primitive geometry, ALGORITHMS.md
// section 2) under joint PD control. Action = 12 normalized joint-position
// increments, applied as in the authors' demo:
//   target += smoothing * (clamp(target + clamp(scale * u, +-max_step), soft limits) - target)
// and tracked by tau = kp (target - q) - kd dq at every physics substep,
// clamped to the torque limits (hip/thigh 23.7 N m, knee 45.4 N m: menagerie).
// Joint order everywhere: FL, FR, RL, RR legs, each hip, thigh, calf.
#pragma once

#include <array>
#include <string>

#include "backend/sim/robot.h"

namespace s2c::sim {

struct Go2Params {
  std::vector<double> kp{20.0, 20.0, 40.0};  // hip, thigh, calf (N m / rad)
  std::vector<double> kd{0.5, 0.5, 1.0};     // hip, thigh, calf (N m s / rad)
  double hip_default = 0.1;                  // abduction, + for left legs, - for right (rad)
  double front_thigh_default = 0.8;          // rad
  double rear_thigh_default = 1.0;           // rad
  double calf_default = -1.5;                // rad
  double increment_scale = 0.5;              // rad per unit action before clamping
  double max_step = 0.5;                     // clamp of one increment (rad)
  double smoothing = 0.3;                    // first-order filter toward the new target
  double soft_limit = 0.95;                  // fraction of each joint range usable by targets
  double stand_height = 0.30;                // reference trunk height of the default hold (m)
  void visit(config::Visitor& v) {
    v.value("kp", kp, 0, 1000, "PD stiffness [hip, thigh, calf] (N m/rad)");
    v.value("kd", kd, 0, 100, "PD damping [hip, thigh, calf] (N m s/rad)");
    v.value("hip_default", hip_default, -1, 1, "default abduction, left legs + (rad)");
    v.value("front_thigh_default", front_thigh_default, -1.5, 3.4, "default front thigh (rad)");
    v.value("rear_thigh_default", rear_thigh_default, -0.5, 4.5, "default rear thigh (rad)");
    v.value("calf_default", calf_default, -2.7, -0.84, "default calf (rad)");
    v.value("increment_scale", increment_scale, 0, 5, "joint increment per unit action (rad)");
    v.value("max_step", max_step, 0, 5, "largest joint increment per control step (rad)");
    v.value("smoothing", smoothing, 0.01, 1, "target smoothing toward the new target");
    v.value("soft_limit", soft_limit, 0.1, 1, "fraction of the joint ranges targets may use");
    v.value("stand_height", stand_height, 0.1, 1, "reference standing trunk height (m)");
  }
};

std::unique_ptr<RobotModel> make_go2_model(const Go2Params& p);

// The model's joint names, in the observation/action order (without prefix).
const std::array<const char*, 12>& go2_joint_names();

}  // namespace s2c::sim
