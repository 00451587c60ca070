// The Go2 model's joint limits, as the driver enforces them: soft position
// limits (each joint's MJCF range shrunk about its middle by
// sim.robots.go2.soft_limit, exactly as backend/sim/robots/go2 clamps its
// targets) and the motors' torque limits (actuator ctrlrange), model order.
// Read from the compiled assets/robots/go2.xml, so the driver and the model
// the policies were trained on cannot disagree.
#pragma once

#include <array>

#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "hardware/go2/frames.h"

namespace s2c::go2 {

struct Go2Limits {
  std::array<double, kJoints> q_lo{}, q_hi{};  // soft position limits (rad)
  std::array<double, kJoints> tau_max{};        // motor torque limit (N m, symmetric)
};

// Builds the world with player 0 = go2 from `sim` (its soft_limit and
// assets) and reads the limits of joints p0_<name> by name. Throws
// InputError for a bad asset or config.
Go2Limits go2_model_limits(const sim::SimConfig& sim, const game::Rules& rules);

}  // namespace s2c::go2
