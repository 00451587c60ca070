#include "backend/console/estimator.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>

namespace s2c::console {

double quat_yaw(const double* q) {
  double r10 = 2 * (q[1] * q[2] + q[0] * q[3]);
  double r00 = 1 - 2 * (q[2] * q[2] + q[3] * q[3]);
  return std::atan2(r10, r00);
}

void yaw_quat(double yaw, double* q) {
  q[0] = std::cos(0.5 * yaw);
  q[1] = q[2] = 0;
  q[3] = std::sin(0.5 * yaw);
}

Estimator::Estimator(const EstimatorParams& p)
    : p_(p), robot_kf_(p.robot_tracking), human_kf_(p.human_tracking), round_kf_(p.human_tracking) {
  human_z_ = p.human_height;
}

void Estimator::on_robot_state(const s2c_lcm::robot_state_t& m, int64_t arrival_us) {
  state_ = m;
  robot_state_us_ = arrival_us;
  ++robot_states_;
  double n = 0;
  for (int k = 0; k < 4; ++k) n += double(m.quaternion[k]) * m.quaternion[k];
  n = std::sqrt(n);
  if (n > 1e-6)
    for (int k = 0; k < 4; ++k) imu_quat_[k] = m.quaternion[k] / n;
  update_robot_quat();
}

void Estimator::on_tracker(const s2c_lcm::tracker_pose_t& m, bool robot, int64_t arrival_us) {
  trial::TrackSample s{double(m.utime) * 1e-6, m.position[0], m.position[1], m.valid != 0};
  double q[4] = {m.orientation[0], m.orientation[1], m.orientation[2], m.orientation[3]};
  if (robot) {
    robot_kf_.update(s);
    if (!m.valid) return;
    robot_track_us_ = arrival_us;
    robot_xy_[0] = m.position[0];
    robot_xy_[1] = m.position[1];
    robot_z_ = m.position[2];
    tracker_yaw_ = quat_yaw(q);
    update_robot_quat();
  } else {
    human_kf_.update(s);
    round_kf_.update(s);
    if (!m.valid) return;
    human_track_us_ = arrival_us;
    human_xy_[0] = m.position[0];
    human_xy_[1] = m.position[1];
    human_z_ = m.position[2];
    human_yaw_ = quat_yaw(q);
    yaw_quat(human_yaw_, human_quat_);
  }
}

void Estimator::update_robot_quat() {
  // Tilt from the IMU (its own yaw removed), heading from the tracker.
  double undo[4], tilt[4], head[4];
  yaw_quat(-quat_yaw(imu_quat_), undo);
  mju_mulQuat(tilt, undo, imu_quat_);
  yaw_quat(tracker_yaw_, head);
  mju_mulQuat(robot_quat_, head, tilt);
  mju_normalize4(robot_quat_);
}

void Estimator::robot(sim::Measurement& out) const {
  double R[9];
  mju_quat2Mat(R, robot_quat_);
  for (int k = 0; k < 4; ++k) out.quat[k] = robot_quat_[k];
  const double v[3] = {robot_kf_.vx(), robot_kf_.vy(), 0.0};
  const double w[3] = {state_.gyroscope[0], state_.gyroscope[1], state_.gyroscope[2]};
  for (int r = 0; r < 3; ++r) {
    out.lin_vel_body[r] = R[0 + r] * v[0] + R[3 + r] * v[1] + R[6 + r] * v[2];
    out.ang_vel_body[r] = w[r];
  }
  auto& p = out.planar;
  p.pos = {robot_xy_[0], robot_xy_[1]};
  p.yaw = tracker_yaw_;
  p.vel = {v[0], v[1]};
  p.yaw_rate = R[6] * w[0] + R[7] * w[1] + R[8] * w[2];
  p.cos_tilt = R[8];
  p.height = robot_z_;
  p.hull = p_.robot_hull;
  out.q.resize(size_t(p_.joints));
  out.dq.resize(size_t(p_.joints));
  for (int i = 0; i < p_.joints && i < 12; ++i) {
    out.q[size_t(i)] = state_.q[i];
    out.dq[size_t(i)] = state_.dq[i];
  }
  for (int l = 0; l < 4; ++l) out.foot_contact[l] = state_.foot_force[l] > p_.foot_contact ? 1.0 : 0.0;
}

void Estimator::human(game::PlayerState& out) const {
  out.pos = {human_xy_[0], human_xy_[1]};
  out.vel = {human_kf_.vx(), human_kf_.vy()};
  out.yaw = human_yaw_;
  out.yaw_rate = 0;
  out.cos_tilt = 1;
  out.height = p_.human_height;
  out.hull = p_.human_hull;
}

}  // namespace s2c::console
