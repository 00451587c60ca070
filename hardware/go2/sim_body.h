// The Go2 of a backend/sim world as its own motors and sensors see it: the
// motor law applied to the model's actuators, and a RobotSample (IMU, joints,
// estimated torques, foot forces) read from the physics. The two stand-ins
// for the real robot use it: Go2SimPort (DDS) and the twin (LCM or DDS).
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <string>

#include "hardware/go2/frames.h"
#include "hardware/go2/unitree_types.h"

namespace s2c::go2 {

class Go2SimBody {
 public:
  // Resolves the go2 named prefix+... in m (joints, actuators, root, feet,
  // the floor); std::runtime_error naming what is missing.
  void bind(const mjModel* m, const std::string& prefix);

  void read_joints(const mjData* d, Joints& q, Joints& dq) const;
  // The Go2 motor law for `cmd` at the current joint state, written to the
  // actuators (every other actuator's control zeroed); returns the torques.
  Joints apply(const JointCommand& cmd, const mjModel* m, mjData* d) const;
  // What the robot reports: quaternion, body-frame gyro, accelerometer
  // (specific force R^T (a - g), body frame), roll/pitch/yaw, joints with the
  // torques last applied, and per-foot normal contact force with the floor.
  void measure(const mjModel* m, const mjData* d, const Joints& tau, RobotSample& s) const;

  int qroot() const { return qroot_; }  // free joint's qpos address
  int vroot() const { return vroot_; }  // and its qvel address

 private:
  std::array<int, kJoints> qadr_{}, dadr_{}, act_{};
  std::array<double, kJoints> tau_limit_{};
  std::array<int, 4> foot_{};
  int qroot_ = 0, vroot_ = 0, floor_ = -1;
};

}  // namespace s2c::go2
