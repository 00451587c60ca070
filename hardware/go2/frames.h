// Conversions between the Go2's wire frames (LowCmd_, LowState_, SDK joint
// order) and s2c's model-order values (robot_cmd_t / robot_state_t order:
// FL, FR, RL, RR legs, each hip, thigh, calf).
//
// Driver side:  JointCommand --fill_lowcmd--> LowCmd_   (sealed, ready to write)
//               LowState_ --robot_state_from_lowstate--> robot_state_t
// Robot side:   LowCmd_ --read_lowcmd--> JointCommand   (after crc_ok)
//               RobotSample --fill_lowstate--> LowState_
#pragma once

#include <array>
#include <cstdint>

#include "backend/comm/messages.h"
#include "hardware/go2/joint_map.h"
#include "hardware/go2/unitree_types.h"

namespace s2c::go2 {

using Joints = std::array<float, kJoints>;

// One motor command per joint, model order. Motor law on the robot:
// tau = tau_ff + kp (q - q_meas) + kd (dq - dq_meas).
struct JointCommand {
  Joints q{}, dq{}, kp{}, kd{}, tau{};
};

// What a robot measures, model order (legs FL, FR, RL, RR for foot forces).
struct RobotSample {
  Joints q{}, dq{}, tau_est{};
  std::array<float, 4> quaternion{1, 0, 0, 0};  // w, x, y, z
  std::array<float, 3> gyroscope{}, accelerometer{}, rpy{};
  std::array<int16_t, 4> foot_force{};
  uint32_t tick = 0;
  float power_v = 0;
};

// The whole frame: head 0xFE 0xEF, level_flag 0xFF, every one of the 20 slots
// in servo mode; slots 12-19 idle (q 2.146e9, dq 16000, kp = kd = tau = 0);
// joints from `c` by name; everything else zero; CRC sealed.
void fill_lowcmd(const JointCommand& c, const JointMap& map, LowCmd& out);
// The 12 joint slots of a frame, in model order (the frame's CRC is not checked here).
JointCommand read_lowcmd(const LowCmd& in, const JointMap& map);

// A lowstate frame as the robot sends it (head, level flag, motors in servo
// mode, CRC sealed with the LowCmd_ rule applied to its 294 words).
void fill_lowstate(const RobotSample& s, const JointMap& map, LowState& out);
// The measured joints of a frame, model order.
RobotSample read_lowstate(const LowState& in, const JointMap& map);

// ROBOT_STATE from a lowstate frame. `utime`: when it was received
// (microseconds since the epoch); `mode`: robot_state_t.mode (0 normal,
// 1 damping, 2 emergency stopped).
s2c_lcm::robot_state_t robot_state_from_lowstate(const LowState& in, const JointMap& map,
                                                 int64_t utime, int8_t mode);

}  // namespace s2c::go2
