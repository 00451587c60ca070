#include "hardware/go2/frames.h"

#include <cstring>

#include "hardware/go2/crc.h"

namespace s2c::go2 {

void fill_lowcmd(const JointCommand& c, const JointMap& map, LowCmd& out) {
  std::memset(&out, 0, sizeof out);
  out.head[0] = kHead0;
  out.head[1] = kHead1;
  out.level_flag = kLevelLow;
  out.gpio = 0;
  for (int s = 0; s < kMotorSlots; ++s) {
    MotorCmd& m = out.motor_cmd[s];
    m.mode = kModeServo;
    m.q = kPosStop;
    m.dq = kVelStop;
    m.tau = m.kp = m.kd = 0.0f;
  }
  for (int i = 0; i < kJoints; ++i) {
    MotorCmd& m = out.motor_cmd[map.sdk_of_model(i)];
    m.q = c.q[size_t(i)];
    m.dq = c.dq[size_t(i)];
    m.kp = c.kp[size_t(i)];
    m.kd = c.kd[size_t(i)];
    m.tau = c.tau[size_t(i)];
  }
  seal(out);
}

JointCommand read_lowcmd(const LowCmd& in, const JointMap& map) {
  JointCommand c;
  for (int i = 0; i < kJoints; ++i) {
    const MotorCmd& m = in.motor_cmd[map.sdk_of_model(i)];
    c.q[size_t(i)] = m.q;
    c.dq[size_t(i)] = m.dq;
    c.kp[size_t(i)] = m.kp;
    c.kd[size_t(i)] = m.kd;
    c.tau[size_t(i)] = m.tau;
  }
  return c;
}

void fill_lowstate(const RobotSample& s, const JointMap& map, LowState& out) {
  std::memset(&out, 0, sizeof out);
  out.head[0] = kHead0;
  out.head[1] = kHead1;
  out.level_flag = kLevelLow;
  for (int k = 0; k < 4; ++k) out.imu_state.quaternion[k] = s.quaternion[size_t(k)];
  for (int k = 0; k < 3; ++k) {
    out.imu_state.gyroscope[k] = s.gyroscope[size_t(k)];
    out.imu_state.accelerometer[k] = s.accelerometer[size_t(k)];
    out.imu_state.rpy[k] = s.rpy[size_t(k)];
  }
  for (int i = 0; i < kJoints; ++i) {
    MotorState& m = out.motor_state[map.sdk_of_model(i)];
    m.mode = kModeServo;
    m.q = m.q_raw = s.q[size_t(i)];
    m.dq = m.dq_raw = s.dq[size_t(i)];
    m.tau_est = s.tau_est[size_t(i)];
  }
  for (int leg = 0; leg < 4; ++leg)
    out.foot_force[map.sdk_leg_of_model_leg(leg)] = s.foot_force[size_t(leg)];
  out.tick = s.tick;
  out.power_v = s.power_v;
  seal(out);
}

RobotSample read_lowstate(const LowState& in, const JointMap& map) {
  RobotSample s;
  for (int k = 0; k < 4; ++k) s.quaternion[size_t(k)] = in.imu_state.quaternion[k];
  for (int k = 0; k < 3; ++k) {
    s.gyroscope[size_t(k)] = in.imu_state.gyroscope[k];
    s.accelerometer[size_t(k)] = in.imu_state.accelerometer[k];
    s.rpy[size_t(k)] = in.imu_state.rpy[k];
  }
  for (int i = 0; i < kJoints; ++i) {
    const MotorState& m = in.motor_state[map.sdk_of_model(i)];
    s.q[size_t(i)] = m.q;
    s.dq[size_t(i)] = m.dq;
    s.tau_est[size_t(i)] = m.tau_est;
  }
  for (int leg = 0; leg < 4; ++leg)
    s.foot_force[size_t(leg)] = in.foot_force[map.sdk_leg_of_model_leg(leg)];
  s.tick = in.tick;
  s.power_v = in.power_v;
  return s;
}

s2c_lcm::robot_state_t robot_state_from_lowstate(const LowState& in, const JointMap& map,
                                                 int64_t utime, int8_t mode) {
  const RobotSample s = read_lowstate(in, map);
  s2c_lcm::robot_state_t m{};
  m.utime = utime;
  m.tick = int64_t(s.tick);
  for (int i = 0; i < kJoints; ++i) {
    m.q[i] = s.q[size_t(i)];
    m.dq[i] = s.dq[size_t(i)];
    m.tau_est[i] = s.tau_est[size_t(i)];
  }
  for (int k = 0; k < 4; ++k) m.quaternion[k] = s.quaternion[size_t(k)];
  for (int k = 0; k < 3; ++k) {
    m.gyroscope[k] = s.gyroscope[size_t(k)];
    m.accelerometer[k] = s.accelerometer[size_t(k)];
  }
  for (int leg = 0; leg < 4; ++leg) m.foot_force[leg] = s.foot_force[size_t(leg)];
  m.battery_voltage = s.power_v;
  m.mode = mode;
  return m;
}

}  // namespace s2c::go2
