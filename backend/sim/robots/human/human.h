// human: the human opponent of hardware trials, as a planar body with human
// limits (top speed about 3 m/s, acceleration about 6 m/s^2). Action = desired
// world-frame velocity, normalized by the top speed (x, y); the heading follows
// the motion. Driven by scripts, keyboard/gamepad input or a replayed track.
#pragma once

#include "backend/sim/robot.h"

namespace s2c::sim {

struct HumanParams {
  double max_speed = 3.0;      // m/s
  double max_accel = 6.0;      // m/s^2
  double radius = 0.25;        // footprint disc (m)
  double track_tau = 0.08;     // velocity tracking time constant (s)
  double max_yaw_rate = 6.0;   // heading turn rate (rad/s)
  void visit(config::Visitor& v) {
    v.value("max_speed", max_speed, 0.1, 15, "top running speed (m/s)");
    v.value("max_accel", max_accel, 0.1, 50, "acceleration limit (m/s^2)");
    v.value("radius", radius, 0.05, 1.0, "footprint disc radius (m)");
    v.value("track_tau", track_tau, 0.005, 5, "velocity tracking time constant (s)");
    v.value("max_yaw_rate", max_yaw_rate, 0.1, 50, "heading turn rate (rad/s)");
  }
};

std::unique_ptr<RobotModel> make_human_model(const HumanParams& p);

}  // namespace s2c::sim
