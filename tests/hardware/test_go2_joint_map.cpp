// SDK joint order (FR, FL, RR, RL) against the model's (FL, FR, RL, RR),
// matched by name, and the frames built and read through that map.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "backend/sim/robots/go2/go2.h"
#include "hardware/go2/crc.h"
#include "hardware/go2/frames.h"
#include "hardware/go2/joint_map.h"

using namespace s2c::go2;

TEST(Go2JointMap, StandardMapPairsNames) {
  const JointMap& m = JointMap::standard();
  const auto& model = s2c::sim::go2_joint_names();
  const auto& sdk = sdk_joint_names();
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(std::string(sdk[size_t(m.sdk_of_model(i))]), std::string(model[size_t(i)]));
    EXPECT_EQ(m.model_of_sdk(m.sdk_of_model(i)), i);
  }
  // The legs swap pairwise: FL_hip (model 0) is SDK slot 3, FR_hip (model 3)
  // slot 0, RL_calf (model 8) slot 11, RR_thigh (model 10) slot 7.
  EXPECT_EQ(m.sdk_of_model(0), 3);
  EXPECT_EQ(m.sdk_of_model(3), 0);
  EXPECT_EQ(m.sdk_of_model(8), 11);
  EXPECT_EQ(m.sdk_of_model(10), 7);
  EXPECT_EQ(m.sdk_leg_of_model_leg(0), 1);  // FL -> SDK leg 1
  EXPECT_EQ(m.sdk_leg_of_model_leg(3), 2);  // RR -> SDK leg 2
}

TEST(Go2JointMap, MissingOrRepeatedNamesAreRefused) {
  auto names = s2c::sim::go2_joint_names();
  names[5] = "FR_knee_joint";
  EXPECT_THROW(JointMap(names, sdk_joint_names()), std::invalid_argument);
  auto twice = s2c::sim::go2_joint_names();
  twice[1] = twice[0];
  EXPECT_THROW(JointMap(twice, sdk_joint_names()), std::invalid_argument);
}

TEST(Go2Frames, LowCmdCarriesHeaderSentinelsAndMappedJoints) {
  JointCommand c;
  for (int i = 0; i < 12; ++i) {
    c.q[size_t(i)] = 0.1f * float(i);
    c.dq[size_t(i)] = -0.01f * float(i);
    c.kp[size_t(i)] = 30.0f + float(i);
    c.kd[size_t(i)] = 1.0f + 0.1f * float(i);
    c.tau[size_t(i)] = 0.5f * float(i) - 2.0f;
  }
  LowCmd f;
  fill_lowcmd(c, JointMap::standard(), f);
  EXPECT_EQ(f.head[0], 0xFE);
  EXPECT_EQ(f.head[1], 0xEF);
  EXPECT_EQ(f.level_flag, 0xFF);
  EXPECT_EQ(f.gpio, 0);
  for (int s = 0; s < 20; ++s) EXPECT_EQ(f.motor_cmd[s].mode, 0x01) << "slot " << s;
  for (int s = 12; s < 20; ++s) {
    EXPECT_FLOAT_EQ(f.motor_cmd[s].q, 2.146e9f);
    EXPECT_FLOAT_EQ(f.motor_cmd[s].dq, 16000.0f);
    EXPECT_EQ(f.motor_cmd[s].kp, 0.0f);
    EXPECT_EQ(f.motor_cmd[s].kd, 0.0f);
    EXPECT_EQ(f.motor_cmd[s].tau, 0.0f);
  }
  // SDK slot 0 is FR_hip = model joint 3; slot 3 is FL_hip = model joint 0.
  EXPECT_FLOAT_EQ(f.motor_cmd[0].q, 0.3f);
  EXPECT_FLOAT_EQ(f.motor_cmd[0].kp, 33.0f);
  EXPECT_FLOAT_EQ(f.motor_cmd[3].q, 0.0f);
  EXPECT_FLOAT_EQ(f.motor_cmd[11].q, 0.8f);  // RL_calf = model 8
  EXPECT_TRUE(crc_ok(f));
  // And back.
  JointCommand r = read_lowcmd(f, JointMap::standard());
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(r.q[size_t(i)], c.q[size_t(i)]);
    EXPECT_EQ(r.dq[size_t(i)], c.dq[size_t(i)]);
    EXPECT_EQ(r.kp[size_t(i)], c.kp[size_t(i)]);
    EXPECT_EQ(r.kd[size_t(i)], c.kd[size_t(i)]);
    EXPECT_EQ(r.tau[size_t(i)], c.tau[size_t(i)]);
  }
}

TEST(Go2Frames, LowStateToRobotStateInModelOrder) {
  RobotSample s;
  for (int i = 0; i < 12; ++i) {
    s.q[size_t(i)] = 0.1f * float(i);
    s.dq[size_t(i)] = 1.0f * float(i);
    s.tau_est[size_t(i)] = -0.5f * float(i);
  }
  s.foot_force = {10, 20, 30, 40};  // FL, FR, RL, RR
  s.quaternion = {0.9f, 0.1f, 0.2f, 0.3f};
  s.gyroscope = {1, 2, 3};
  s.accelerometer = {0.1f, 0.2f, 9.8f};
  s.tick = 1234;
  s.power_v = 28.5f;
  LowState w;
  fill_lowstate(s, JointMap::standard(), w);
  // On the wire, slot 0 is FR_hip (model 3) and foot 0 is FR (model leg 1).
  EXPECT_FLOAT_EQ(w.motor_state[0].q, 0.3f);
  EXPECT_EQ(w.foot_force[0], 20);
  EXPECT_EQ(w.foot_force[1], 10);
  EXPECT_EQ(w.head[0], 0xFE);
  auto m = robot_state_from_lowstate(w, JointMap::standard(), 777, 1);
  EXPECT_EQ(m.utime, 777);
  EXPECT_EQ(m.tick, 1234);
  EXPECT_EQ(m.mode, 1);
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(m.q[i], s.q[size_t(i)]);
    EXPECT_EQ(m.dq[i], s.dq[size_t(i)]);
    EXPECT_EQ(m.tau_est[i], s.tau_est[size_t(i)]);
  }
  for (int l = 0; l < 4; ++l) EXPECT_EQ(m.foot_force[l], s.foot_force[size_t(l)]);
  EXPECT_FLOAT_EQ(m.quaternion[0], 0.9f);
  EXPECT_FLOAT_EQ(m.gyroscope[2], 3.0f);
  EXPECT_FLOAT_EQ(m.accelerometer[2], 9.8f);
  EXPECT_FLOAT_EQ(m.battery_voltage, 28.5f);
}
