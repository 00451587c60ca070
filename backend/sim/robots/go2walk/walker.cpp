#include "backend/sim/robots/go2walk/walker.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "backend/base/error.h"
#include "backend/base/paths.h"

namespace s2c::sim {

gait::TrotParams Go2WalkParams::trot() const {
  gait::TrotParams t;
  t.period_s = period_s;
  t.duty = duty;
  t.swing_height = swing_height;
  t.foot_height = foot_height;
  t.forward_shift = forward_shift;
  t.lateral_out = lateral_out;
  t.raibert_gain = raibert_gain;
  t.max_reach = max_reach;
  t.velocity_gain = velocity_gain;
  t.attitude_gain = attitude_gain;
  return t;
}

std::shared_ptr<const policy::TaskPolicy> load_walker_policy(const Go2WalkParams& p) {
  if (p.policy.empty()) return nullptr;
  namespace fs = std::filesystem;
  const std::string path = fs::path(p.policy).is_absolute() ? p.policy : asset_path(p.policy);
  if (!fs::exists(path))
    throw InputError(path + ": robots.go2walk.policy: no such walker checkpoint (set it to \"\" "
                     "to walk on the gait alone, or train one with `s2c walker train`)");
  nn::Checkpoint ck = nn::Checkpoint::load(path);
  auto pol = std::make_shared<policy::TaskPolicy>(policy::TaskPolicy::load(ck, "walker"));
  const auto& m = pol->meta();
  if (m.layout != kWalkerObsLayout || m.obs_dim != kWalkerObsDim || m.act_dim != kWalkerActDim)
    throw InputError(path + ": walker layout '" + m.layout + "' (" + std::to_string(m.obs_dim) +
                     " -> " + std::to_string(m.act_dim) + "), expected '" + kWalkerObsLayout +
                     "' (" + std::to_string(kWalkerObsDim) + " -> " +
                     std::to_string(kWalkerActDim) + ")");
  return pol;
}

Go2Joints walker_targets(const Go2WalkParams& p, double clock, const std::array<double, 3>& cmd,
                         const gait::GaitFeedback& fb, const float* residual) {
  Go2Joints q = gait::joint_targets(p.trot(), clock, {cmd[0], cmd[1], cmd[2]}, fb);
  for (int i = 0; i < kWalkerActDim; ++i) q[size_t(i)] += p.residual_scale * residual[i];
  return q;
}

Walker::Walker(const Go2WalkParams& p, double substep_dt) : p_(p), trot_(p.trot()), dt_(substep_dt) {}

void Walker::reset() {
  clock_ = 0;
  cmd_ = want_ = {};
  fb_ = {};
  residual_ = {};
}

void Walker::begin_step(const Measurement& m, const double* cmd, float* obs) {
  // The request clipped to the limits; substep_targets ramps toward it.
  auto fin = [](double x) { return std::isfinite(x) ? x : 0.0; };
  want_ = {std::clamp(fin(cmd[0]), -p_.max_backward, p_.max_forward),
           std::clamp(fin(cmd[1]), -p_.max_lateral, p_.max_lateral),
           std::clamp(fin(cmd[2]), -p_.max_yaw_rate, p_.max_yaw_rate)};
  double R[9];
  mju_quat2Mat(R, m.quat);
  fb_.velocity = {m.lin_vel_body[0], m.lin_vel_body[1], m.planar.yaw_rate};
  fb_.gravity = {-R[6], -R[7], -R[8]};
  for (int k = 0; k < 3; ++k) {
    obs[k] = float(m.ang_vel_body[k]);
    obs[3 + k] = float(-R[6 + k]);
    obs[6 + k] = float(cmd_[size_t(k)]);
    obs[9 + k] = float(m.lin_vel_body[k]);
  }
  const Go2Joints g = walker_targets(p_, clock_, cmd_, fb_, residual_.data());
  for (int i = 0; i < 12; ++i) {
    const bool have = i < int(m.q.size()) && i < int(m.dq.size());
    obs[12 + i] = float(have ? m.q[size_t(i)] - g[size_t(i)] : 0.0);
    obs[24 + i] = float(have ? m.dq[size_t(i)] : 0.0);
    obs[36 + i] = residual_[size_t(i)];
  }
  obs[48] = float(std::sin(2 * M_PI * clock_));
  obs[49] = float(std::cos(2 * M_PI * clock_));
}

void Walker::set_residual(const float* r) {
  for (int i = 0; i < kWalkerActDim; ++i)
    residual_[size_t(i)] = std::isfinite(r[i]) ? std::clamp(r[i], -1.0f, 1.0f) : 0.0f;
}

Go2Joints Walker::substep_targets() {
  // The integral of the velocity shortfall, bounded (anti-windup).
  // For the turn rate that integral is the heading lag, so its gain is a
  // heading hold's.
  for (int k = 0; k < 3; ++k) {
    double& b = fb_.bias[size_t(k)];
    const double gain = k < 2 ? p_.integral_gain : p_.heading_gain;
    const double bound = k < 2 ? 0.5 : 1.0;
    b = std::clamp(b + gain * (cmd_[size_t(k)] - fb_.velocity[size_t(k)]) * dt_, -bound, bound);
  }
  const double lim[3] = {p_.max_accel * dt_, p_.max_accel * dt_, p_.max_yaw_accel * dt_};
  for (int k = 0; k < 3; ++k)
    cmd_[size_t(k)] += std::clamp(want_[size_t(k)] - cmd_[size_t(k)], -lim[k], lim[k]);
  Go2Joints q = walker_targets(p_, clock_, cmd_, fb_, residual_.data());
  clock_ += dt_ / trot_.period_s;
  if (clock_ >= 1.0) clock_ -= std::floor(clock_);
  return q;
}

void Walker::save(BlobWriter& w) const {
  w.put(clock_);
  w.put(cmd_);
  w.put(want_);
  w.put(fb_.velocity);
  w.put(fb_.gravity);
  w.put(fb_.bias);
  w.put(residual_);
}

void Walker::load(BlobReader& r) {
  clock_ = r.get<double>();
  cmd_ = r.get<std::array<double, 3>>();
  want_ = r.get<std::array<double, 3>>();
  fb_.velocity = r.get<gait::Vec3>();
  fb_.gravity = r.get<gait::Vec3>();
  fb_.bias = r.get<gait::Vec3>();
  residual_ = r.get<std::array<float, kWalkerActDim>>();
}

}  // namespace s2c::sim
