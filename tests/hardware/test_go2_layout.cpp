// The generated unitree_go::msg::dds_ types have the reference layout
// (Unitree's unitree_go LowCmd/LowState): sizes, field offsets, type names.
#include <gtest/gtest.h>

#include <cstddef>
#include <string>

#include "hardware/go2/unitree_types.h"

using namespace s2c::go2;

TEST(Go2Layout, LowCmdSizeAndOffsets) {
  EXPECT_EQ(sizeof(LowCmd), 812u);
  EXPECT_EQ(offsetof(LowCmd, head), 0u);
  EXPECT_EQ(offsetof(LowCmd, level_flag), 2u);
  EXPECT_EQ(offsetof(LowCmd, frame_reserve), 3u);
  EXPECT_EQ(offsetof(LowCmd, sn), 4u);
  EXPECT_EQ(offsetof(LowCmd, version), 12u);
  EXPECT_EQ(offsetof(LowCmd, bandwidth), 20u);
  EXPECT_EQ(offsetof(LowCmd, motor_cmd), 24u);
  EXPECT_EQ(offsetof(LowCmd, bms_cmd), 24u + 20u * 36u);
  EXPECT_EQ(offsetof(LowCmd, wireless_remote), 748u);
  EXPECT_EQ(offsetof(LowCmd, led), 788u);
  EXPECT_EQ(offsetof(LowCmd, fan), 800u);
  EXPECT_EQ(offsetof(LowCmd, gpio), 802u);
  EXPECT_EQ(offsetof(LowCmd, reserve), 804u);
  EXPECT_EQ(offsetof(LowCmd, crc), 808u);
}

TEST(Go2Layout, MotorCmd) {
  EXPECT_EQ(sizeof(MotorCmd), 36u);
  EXPECT_EQ(offsetof(MotorCmd, mode), 0u);
  EXPECT_EQ(offsetof(MotorCmd, q), 4u);
  EXPECT_EQ(offsetof(MotorCmd, dq), 8u);
  EXPECT_EQ(offsetof(MotorCmd, tau), 12u);
  EXPECT_EQ(offsetof(MotorCmd, kp), 16u);
  EXPECT_EQ(offsetof(MotorCmd, kd), 20u);
  EXPECT_EQ(offsetof(MotorCmd, reserve), 24u);
  EXPECT_EQ(sizeof(unitree_go_msg_dds__BmsCmd_), 4u);
}

TEST(Go2Layout, LowStateSizeAndOffsets) {
  EXPECT_EQ(sizeof(LowState), 1180u);
  EXPECT_EQ(offsetof(LowState, bandwidth), 20u);
  EXPECT_EQ(offsetof(LowState, imu_state), 24u);
  EXPECT_EQ(sizeof(unitree_go_msg_dds__IMUState_), 56u);
  EXPECT_EQ(offsetof(LowState, motor_state), 80u);
  EXPECT_EQ(sizeof(MotorState), 48u);
  EXPECT_EQ(offsetof(MotorState, temperature), 32u);
  EXPECT_EQ(offsetof(MotorState, lost), 36u);
  EXPECT_EQ(offsetof(LowState, bms_state), 80u + 20u * 48u);
  EXPECT_EQ(sizeof(unitree_go_msg_dds__BmsState_), 44u);
  EXPECT_EQ(offsetof(LowState, foot_force), 1084u);
  EXPECT_EQ(offsetof(LowState, foot_force_est), 1092u);
  EXPECT_EQ(offsetof(LowState, tick), 1100u);
  EXPECT_EQ(offsetof(LowState, wireless_remote), 1104u);
  EXPECT_EQ(offsetof(LowState, bit_flag), 1144u);
  EXPECT_EQ(offsetof(LowState, adc_reel), 1148u);
  EXPECT_EQ(offsetof(LowState, temperature_ntc1), 1152u);
  EXPECT_EQ(offsetof(LowState, power_v), 1156u);
  EXPECT_EQ(offsetof(LowState, power_a), 1160u);
  EXPECT_EQ(offsetof(LowState, fan_frequency), 1164u);
  EXPECT_EQ(offsetof(LowState, reserve), 1172u);
  EXPECT_EQ(offsetof(LowState, crc), 1176u);
}

TEST(Go2Layout, DdsTypeNamesAndSizes) {
  EXPECT_EQ(std::string(lowcmd_descriptor().m_typename), "unitree_go::msg::dds_::LowCmd_");
  EXPECT_EQ(std::string(lowstate_descriptor().m_typename), "unitree_go::msg::dds_::LowState_");
  EXPECT_EQ(lowcmd_descriptor().m_size, 812u);
  EXPECT_EQ(lowstate_descriptor().m_size, 1180u);
  // Keyless: no key fields.
  EXPECT_EQ(lowcmd_descriptor().m_nkeys, 0u);
  EXPECT_EQ(lowstate_descriptor().m_nkeys, 0u);
}
