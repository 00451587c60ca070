// The go2 model's mechanics shared by every go2 robot type: the ids of its
// joints, motors and feet in a compiled world, the per-episode randomization
// (foot/trunk friction, payload, PD gain scales, latency), the joint PD law
// tau = kp (target - q) - kd dq clamped to the torque limits at every physics
// substep, pushes, the measurement and the snapshot of its control state.
// robots/go2 (joint-increment actions) and robots/go2walk (velocity actions
// through the walker) differ only in how they set `target`.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <string>
#include <vector>

#include "backend/sim/robot.h"
#include "backend/sim/robots/go2/action_law.h"

namespace s2c::sim {

class Go2Body {
 public:
  Go2Body(const mjModel* m, const std::string& prefix, const Go2Params& p, game::Hull hull);

  // Places the trunk at `pose`, legs in the default pose at rest; targets =
  // the default pose; draws applied to the writable model copy (when given).
  void reset(mjModel* m_writable, const mjModel* base, mjData* d, const game::Pose2& pose,
             const RobotRandomization& rnd);
  // The PD torques toward `target` (prev_target while the drawn latency
  // lasts) for this substep, and the push.
  void pd(mjData* d, int substep) { pd_to(d, substep < latency_ ? prev_target : target); }
  // The PD torques toward joint targets t (and target velocities t_dot, 0
  // when null) for this substep, and the push.
  void pd_to(mjData* d, const Go2Joints& t, const Go2Joints* t_dot = nullptr);
  void measure(const mjModel* m, const mjData* d, Measurement& out) const;
  void save(BlobWriter& w) const;
  void load(BlobReader& r);

  const Go2Params& params() const { return p_; }
  const Go2Joints& default_pose() const { return default_; }
  int latency_substeps() const { return latency_; }

  Go2Joints target{}, prev_target{};
  Push push;

 private:
  Go2Params p_;
  game::Hull hull_;
  Go2Joints default_{}, tau_max_{};
  std::array<int, 12> qadr_{}, dadr_{}, act_{};
  std::array<int, 4> foot_{};
  std::vector<int> geoms_;
  int trunk_ = -1, qroot_ = -1, vroot_ = -1, floor_ = -1;
  double kp_scale_ = 1, kd_scale_ = 1;
  int latency_ = 0;
};

}  // namespace s2c::sim
