// State estimation for the live console: from the latest ROBOT_STATE and the
// two trackers' TRACKER_POSE samples to the sim::Measurement of the robot and
// the game::PlayerState of the human — the same structures the simulation
// fills from mjData, so observations, the filter and the referee run the
// same code on hardware as in training.
//
// Robot: position, height and heading from its tracker (trunk centre, x
// forward); planar velocity from a constant-acceleration Kalman filter on the
// tracker track (trial::HumanKinematics with `robot_tracking` settings); roll
// and pitch from the IMU quaternion, combined with the tracker's heading (the
// IMU's yaw drifts); body rates from the gyroscope; joints from ROBOT_STATE;
// foot contacts from foot_force above a threshold. Human: tracker position,
// filtered velocity (`human_metrics` settings, which also give the live speed
// and running peaks), heading from the tracker, upright.
//
// Arrival times (any monotonic clock, microseconds) are what the watchdog
// checks; sample times (utime) drive the filters.
#pragma once

#include <cstdint>
#include <vector>

#include "backend/comm/messages.h"
#include "backend/game/referee.h"
#include "backend/sim/robot.h"
#include "backend/trial/human_metrics.h"

namespace s2c::console {

struct EstimatorParams {
  trial::KinematicsParams robot_tracking;
  trial::KinematicsParams human_tracking;
  double foot_contact = 20;   // foot_force above this is a contact
  int joints = 12;            // joint count of the robot model (0: rigid body)
  game::Hull robot_hull, human_hull;
  double human_height = 0.9;  // referee height of the human (upright)
};

class Estimator {
 public:
  explicit Estimator(const EstimatorParams& p);

  void on_robot_state(const s2c_lcm::robot_state_t& m, int64_t arrival_us);
  // `robot`: the sample is the robot's tracker (else the human's).
  void on_tracker(const s2c_lcm::tracker_pose_t& m, bool robot, int64_t arrival_us);
  // A new round: the human's running peaks restart (a second copy of the
  // filter restarts, so the estimate itself stays continuous).
  void reset_peaks() { round_kf_.reset(); }

  // Milliseconds since the last accepted (valid, for trackers) sample; -1 never.
  double robot_state_age_ms(int64_t now_us) const { return age(robot_state_us_, now_us); }
  double robot_tracker_age_ms(int64_t now_us) const { return age(robot_track_us_, now_us); }
  double human_tracker_age_ms(int64_t now_us) const { return age(human_track_us_, now_us); }

  // Current estimates (allocation-free after the first call).
  void robot(sim::Measurement& out) const;
  void human(game::PlayerState& out) const;
  // Robot tracker height and orientation, for TRIAL_STATE.
  double robot_z() const { return robot_z_; }
  double human_z() const { return human_z_; }
  const double* robot_quat() const { return robot_quat_; }  // w, x, y, z (tracker yaw + IMU tilt)
  const double* human_quat() const { return human_quat_; }

  const trial::HumanKinematics& human_filter() const { return human_kf_; }
  double human_speed() const { return human_kf_.speed(); }
  double human_peak_speed() const { return round_kf_.peak_speed(); }
  double human_peak_accel() const { return round_kf_.peak_accel(); }
  int64_t robot_state_count() const { return robot_states_; }

 private:
  static double age(int64_t t, int64_t now) { return t < 0 ? -1.0 : double(now - t) * 1e-3; }
  void update_robot_quat();

  EstimatorParams p_;
  trial::HumanKinematics robot_kf_, human_kf_, round_kf_;
  int64_t robot_state_us_ = -1, robot_track_us_ = -1, human_track_us_ = -1;
  int64_t robot_states_ = 0;
  s2c_lcm::robot_state_t state_{};
  double robot_xy_[2] = {0, 0}, human_xy_[2] = {0, 0};
  double robot_z_ = 0.3, human_z_ = 0.9;
  double tracker_yaw_ = 0, human_yaw_ = 0;
  double robot_quat_[4] = {1, 0, 0, 0}, human_quat_[4] = {1, 0, 0, 0};
  double imu_quat_[4] = {1, 0, 0, 0};
};

// Yaw (rad) of a w, x, y, z quaternion (rotation about world z of body x).
double quat_yaw(const double* q);
// Quaternion of a rotation about z by `yaw`.
void yaw_quat(double yaw, double* q);

}  // namespace s2c::console
