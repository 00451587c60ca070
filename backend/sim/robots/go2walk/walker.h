// The go2 walker: a velocity-tracking locomotion controller, a trot gait
// generator (robots/go2/gait.h) with a learned residual on top, in the manner
// of policies modulating trajectory generators:
//
//   q_target = gait(clock, v_cmd, v_measured) + residual_scale * r,   r in [-1, 1]^12
//
// tracked by the go2's joint PD law at every physics substep. The residual
// r comes from a small policy (trained by `s2c walker train`, shipped under
// assets/walker/) evaluated once per control step on the walker observation;
// without one, r = 0 and the gait alone walks.
//
// Walker observation (kWalkerObsDim, layout kWalkerObsLayout):
//   [0:3]   trunk angular velocity (body frame)
//   [3:6]   projected gravity (body frame)
//   [6:9]   the ramped command (vx, vy, wz)
//   [9:12]  trunk linear velocity (body frame)
//   [12:24] joint positions minus the gait's targets at this instant
//   [24:36] joint velocities
//   [36:48] the previous residual r
//   [48:50] sin, cos of 2 pi clock
// The command a walker follows is ramped toward the one asked for within
// max_accel / max_yaw_accel, so a step change does not trip the gait.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "backend/base/blob.h"
#include "backend/base/config.h"
#include "backend/policy/task_policy.h"
#include "backend/sim/robot.h"
#include "backend/sim/robots/go2/action_law.h"
#include "backend/sim/robots/go2/gait.h"

namespace s2c::sim {

inline constexpr int kWalkerObsDim = 50;
inline constexpr int kWalkerActDim = 12;
inline constexpr const char* kWalkerObsLayout = "walker-obs-v1";

struct Go2WalkParams {
  // Command limits (what the walker tracks; the planar model's are higher).
  double max_forward = 0.8, max_backward = 0.5, max_lateral = 0.4, max_yaw_rate = 1.5;
  double max_accel = 2.0, max_yaw_accel = 6.0;
  // Gait.
  double period_s = 0.24, duty = 0.5, swing_height = 0.06, foot_height = -0.30;
  double forward_shift = 0.0, lateral_out = 0.0, raibert_gain = 0.1, max_reach = 0.16;
  double velocity_gain = 0.5, integral_gain = 1.0, heading_gain = 6.0, attitude_gain = 1.0;
  // PD gains of the walker's joints [hip, thigh, calf] (stiffer than the
  // joint-level go2's, which a learned joint policy compensates).
  std::vector<double> kp{90.0, 90.0, 180.0}, kd{2.25, 2.25, 4.5};
  // Learned residual.
  // Residual checkpoint relative to assets/ ("": the gait alone); the shipped
  // one was trained by `s2c walker train --config assets/walker/walker.yaml`.
  std::string policy = "walker/walker.ckpt";
  double residual_scale = 0.25;                    // rad per unit residual
  void visit(config::Visitor& v) {
    v.value("max_forward", max_forward, 0.01, 5, "top forward command (m/s)");
    v.value("max_backward", max_backward, 0.0, 5, "top backward command (m/s)");
    v.value("max_lateral", max_lateral, 0.0, 5, "top sideways command (m/s)");
    v.value("max_yaw_rate", max_yaw_rate, 0.01, 10, "top turning command (rad/s)");
    v.value("max_accel", max_accel, 0.01, 50, "command ramp (m/s^2)");
    v.value("max_yaw_accel", max_yaw_accel, 0.01, 200, "command ramp of the turn rate (rad/s^2)");
    v.value("period_s", period_s, 0.1, 2, "gait cycle (s)");
    v.value("duty", duty, 0.2, 0.9, "stance fraction of a cycle");
    v.value("swing_height", swing_height, 0, 0.2, "foot lift at mid-swing (m)");
    v.value("foot_height", foot_height, -0.42, -0.1, "stance foot centre below the hips (m)");
    v.value("forward_shift", forward_shift, -0.1, 0.1, "nominal feet ahead of the hips (m)");
    v.value("lateral_out", lateral_out, -0.05, 0.1, "nominal feet outward of the thighs (m)");
    v.value("raibert_gain", raibert_gain, 0, 0.5, "foot placement per m/s of velocity error (s)");
    v.value("max_reach", max_reach, 0.01, 0.3, "largest half stride (m)");
    v.value("velocity_gain", velocity_gain, 0, 5, "stance sweep per m/s of velocity shortfall");
    v.value("integral_gain", integral_gain, 0, 20,
            "stance sweep bias per m of accumulated velocity shortfall (1/s)");
    v.value("heading_gain", heading_gain, 0, 50,
            "turn sweep bias per rad of heading lag behind the integrated turn command (1/s)");
    v.value("attitude_gain", attitude_gain, 0, 10, "foot height per unit tilt x lever arm");
    v.value("kp", kp, 0, 1000, "walker PD stiffness [hip, thigh, calf] (N m/rad)");
    v.value("kd", kd, 0, 100, "walker PD damping [hip, thigh, calf] (N m s/rad)");
    v.value("policy", policy, {}, "walker residual checkpoint under assets/ (empty: the gait alone)");
    v.value("residual_scale", residual_scale, 0, 1, "joint offset per unit residual (rad)");
  }
  gait::TrotParams trot() const;
};

// Loads the residual policy named by p.policy (nullptr when p.policy is
// empty). InputError naming the file when it is missing or does not fit.
std::shared_ptr<const policy::TaskPolicy> load_walker_policy(const Go2WalkParams& p);

class Walker {
 public:
  Walker(const Go2WalkParams& p, double substep_dt);
  void reset();
  // One control step: the command to ramp toward (vx, vy, wz; clipped to the
  // limits) and the walker observation of this instant.
  void begin_step(const Measurement& m, const double* cmd, float* obs);
  // The residual for this control step (kWalkerActDim values, clipped to [-1, 1]).
  void set_residual(const float* r);
  // Joint targets for the coming substep; ramps the command one substep
  // toward the request and advances the clock by one substep.
  Go2Joints substep_targets();
  double clock() const { return clock_; }
  const std::array<double, 3>& command() const { return cmd_; }
  void save(BlobWriter& w) const;
  void load(BlobReader& r);

 private:
  Go2WalkParams p_;
  gait::TrotParams trot_;
  double dt_;
  double clock_ = 0;
  std::array<double, 3> cmd_{}, want_{};
  gait::GaitFeedback fb_;
  std::array<float, kWalkerActDim> residual_{};
};

// A control step's walker targets without MuJoCo: the gait at `clock` plus
// the scaled residual (what Walker::substep_targets returns).
Go2Joints walker_targets(const Go2WalkParams& p, double clock, const std::array<double, 3>& cmd,
                         const gait::GaitFeedback& fb, const float* residual);

}  // namespace s2c::sim
