// planar: a fast Go2 stand-in for training on small machines. A rigid body
// with the Go2 hull moving in the plane; action = normalized body-frame
// velocity command (forward, lateral, yaw rate) tracked under acceleration limits.
#pragma once

#include "backend/sim/robot.h"

namespace s2c::sim {

struct PlanarParams {
  double max_forward = 2.0;     // m/s
  double max_backward = 1.0;    // m/s
  double max_lateral = 1.0;     // m/s
  double max_yaw_rate = 3.0;    // rad/s
  double max_accel = 4.0;       // m/s^2
  double max_yaw_accel = 12.0;  // rad/s^2
  double track_tau = 0.05;      // velocity tracking time constant (s)
  void visit(config::Visitor& v) {
    v.value("max_forward", max_forward, 0.01, 20, "top forward speed (m/s)");
    v.value("max_backward", max_backward, 0.0, 20, "top backward speed (m/s)");
    v.value("max_lateral", max_lateral, 0.0, 20, "top sideways speed (m/s)");
    v.value("max_yaw_rate", max_yaw_rate, 0.01, 50, "top turning rate (rad/s)");
    v.value("max_accel", max_accel, 0.01, 100, "planar acceleration limit (m/s^2)");
    v.value("max_yaw_accel", max_yaw_accel, 0.01, 500, "yaw acceleration limit (rad/s^2)");
    v.value("track_tau", track_tau, 0.005, 5, "velocity tracking time constant (s)");
  }
};

std::unique_ptr<RobotModel> make_planar_model(const PlanarParams& p);

// What every velocity-commanded robot of the Go2's size shares with the
// planar stand-in: the Go2's hull, the 3-number action (forward, lateral,
// yaw rate, scaled by `limits`), the planar observation blocks and the
// scripted strategies' velocity action. planar and go2walk derive from it,
// so their policies and filters are interchangeable.
class PlanarLikeModel : public RobotModel {
 public:
  explicit PlanarLikeModel(const PlanarParams& limits) : limits_(limits) {}
  game::Hull hull() const override { return {0.29, 0.193, 0.05, 0.0}; }
  int action_dim() const override { return 3; }
  int policy_proprio_dim() const override;
  int filter_proprio_dim() const override;
  void policy_proprio(const Measurement& m, double* out) const override;
  void filter_proprio(const Measurement& m, double* out) const override;
  bool velocity_action(const Measurement& m, game::Vec2 v_world, double desired_yaw,
                       double* a) const override;
  const PlanarParams& limits() const { return limits_; }
  const PlanarParams* velocity_limits() const override { return &limits_; }

 private:
  PlanarParams limits_;
};

// The velocity command a normalized action means (shared by the simulated
// robot and the console, which sends it in ROBOT_CMD): forward (m/s, scaled by
// max_forward ahead and max_backward behind), lateral (m/s), yaw rate (rad/s).
struct PlanarCommand {
  double forward = 0, lateral = 0, yaw_rate = 0;
};
// `a`: 3 normalized values (non-finite count as 0, the rest clipped to [-1, 1]).
PlanarCommand planar_command(const PlanarParams& p, const double* a);
// The inverse (a velocity robot such as the twin receiving ROBOT_CMD), clipped to [-1, 1].
void planar_action(const PlanarParams& p, const PlanarCommand& c, double* a);
// The normalized action that tracks world-frame velocity v_world and turns
// toward desired_yaw (scripted strategies) for any velocity-commanded robot
// with these limits.
void planar_velocity_action(const PlanarParams& p, const Measurement& m, game::Vec2 v_world,
                            double desired_yaw, double* a);

}  // namespace s2c::sim
