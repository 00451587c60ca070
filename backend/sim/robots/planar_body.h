// Shared mechanics of the rigid planar bodies (robots/planar and robots/human):
// slide x, slide y and hinge yaw joints driven by force/torque motors that track
// a velocity command under acceleration limits.
#pragma once

#include <mujoco/mujoco.h>

#include <string>
#include <vector>

#include "backend/sim/robot.h"

namespace s2c::sim {

struct PlanarBody {
  int body = -1;
  int qx = -1, qy = -1, qyaw = -1;  // qpos addresses
  int vx = -1, vy = -1, vyaw = -1;  // qvel addresses
  int ax = -1, ay = -1, atz = -1;   // actuators
  std::vector<int> geoms;           // the body's geoms (friction randomization)
  double height = 0;                // trunk centre height (m)

  // Resolves the ids of prefix+"trunk", "x", "y", "yaw", "fx", "fy", "tz".
  void bind(const mjModel* m, const std::string& prefix);
  void place(const mjModel* m, mjData* d, const game::Pose2& pose) const;
  // World-frame planar state.
  void measure(const mjModel* m, const mjData* d, const game::Hull& hull, Measurement& out) const;
  // Motor forces that move the body's velocity toward v_ref (world) and its yaw
  // rate toward w_ref within the acceleration limits; tau: tracking time constant.
  void track(const mjModel* m, mjData* d, game::Vec2 v_ref, double w_ref, double max_accel,
             double max_yaw_accel, double tau) const;
  void apply_randomization(mjModel* mw, const mjModel* base, const RobotRandomization& r) const;
};

}  // namespace s2c::sim
