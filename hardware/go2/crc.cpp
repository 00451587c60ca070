#include "hardware/go2/crc.h"

#include <bit>
#include <cstring>

namespace s2c::go2 {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the Go2 CRC is defined over the little-endian layout");

constexpr uint32_t kPoly = 0x04C11DB7u;

constexpr std::array<uint32_t, 256> make_table() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t r = i << 24;
    for (int b = 0; b < 8; ++b) r = (r & 0x80000000u) ? (r << 1) ^ kPoly : r << 1;
    t[i] = r;
  }
  return t;
}
constexpr std::array<uint32_t, 256> kTable = make_table();

inline uint32_t feed(uint32_t crc, uint8_t byte) {
  return (crc << 8) ^ kTable[((crc >> 24) ^ byte) & 0xFFu];
}

template <size_t N>
struct Image {
  std::array<uint8_t, N> bytes{};
  template <class F>
  void put(size_t offset, const F& field) {
    std::memcpy(bytes.data() + offset, &field, sizeof field);
  }
};

template <size_t N>
uint32_t crc_of_words(const std::array<uint8_t, N>& img, size_t words) {
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t w = 0; w < words; ++w) {
    // Little-endian word w, most significant byte first.
    for (int b = 3; b >= 0; --b) crc = feed(crc, img[4 * w + size_t(b)]);
  }
  return crc;
}

}  // namespace

uint32_t crc32_mpeg2(const uint8_t* data, size_t n, uint32_t crc) {
  for (size_t i = 0; i < n; ++i) crc = feed(crc, data[i]);
  return crc;
}

uint32_t crc32_mpeg2_words(const uint32_t* words, size_t n, uint32_t crc) {
  for (size_t i = 0; i < n; ++i)
    for (int s = 24; s >= 0; s -= 8) crc = feed(crc, uint8_t(words[i] >> s));
  return crc;
}

#define S2C_PUT(img, type, obj, field) img.put(offsetof(type, field), obj.field)

std::array<uint8_t, kLowCmdBytes> natural_image(const LowCmd& c) {
  Image<kLowCmdBytes> img;
  S2C_PUT(img, LowCmd, c, head);
  S2C_PUT(img, LowCmd, c, level_flag);
  S2C_PUT(img, LowCmd, c, frame_reserve);
  S2C_PUT(img, LowCmd, c, sn);
  S2C_PUT(img, LowCmd, c, version);
  S2C_PUT(img, LowCmd, c, bandwidth);
  for (int i = 0; i < kMotorSlots; ++i) {
    const MotorCmd& m = c.motor_cmd[i];
    const size_t base = offsetof(LowCmd, motor_cmd) + size_t(i) * sizeof(MotorCmd);
    img.put(base + offsetof(MotorCmd, mode), m.mode);
    img.put(base + offsetof(MotorCmd, q), m.q);
    img.put(base + offsetof(MotorCmd, dq), m.dq);
    img.put(base + offsetof(MotorCmd, tau), m.tau);
    img.put(base + offsetof(MotorCmd, kp), m.kp);
    img.put(base + offsetof(MotorCmd, kd), m.kd);
    img.put(base + offsetof(MotorCmd, reserve), m.reserve);
  }
  img.put(offsetof(LowCmd, bms_cmd) + offsetof(unitree_go_msg_dds__BmsCmd_, off), c.bms_cmd.off);
  img.put(offsetof(LowCmd, bms_cmd) + offsetof(unitree_go_msg_dds__BmsCmd_, reserve),
          c.bms_cmd.reserve);
  S2C_PUT(img, LowCmd, c, wireless_remote);
  S2C_PUT(img, LowCmd, c, led);
  S2C_PUT(img, LowCmd, c, fan);
  S2C_PUT(img, LowCmd, c, gpio);
  S2C_PUT(img, LowCmd, c, reserve);
  S2C_PUT(img, LowCmd, c, crc);
  return img.bytes;
}

std::array<uint8_t, kLowStateBytes> natural_image(const LowState& s) {
  Image<kLowStateBytes> img;
  S2C_PUT(img, LowState, s, head);
  S2C_PUT(img, LowState, s, level_flag);
  S2C_PUT(img, LowState, s, frame_reserve);
  S2C_PUT(img, LowState, s, sn);
  S2C_PUT(img, LowState, s, version);
  S2C_PUT(img, LowState, s, bandwidth);
  {
    using Imu = unitree_go_msg_dds__IMUState_;
    const size_t base = offsetof(LowState, imu_state);
    img.put(base + offsetof(Imu, quaternion), s.imu_state.quaternion);
    img.put(base + offsetof(Imu, gyroscope), s.imu_state.gyroscope);
    img.put(base + offsetof(Imu, accelerometer), s.imu_state.accelerometer);
    img.put(base + offsetof(Imu, rpy), s.imu_state.rpy);
    img.put(base + offsetof(Imu, temperature), s.imu_state.temperature);
  }
  for (int i = 0; i < kMotorSlots; ++i) {
    const MotorState& m = s.motor_state[i];
    const size_t base = offsetof(LowState, motor_state) + size_t(i) * sizeof(MotorState);
    img.put(base + offsetof(MotorState, mode), m.mode);
    img.put(base + offsetof(MotorState, q), m.q);
    img.put(base + offsetof(MotorState, dq), m.dq);
    img.put(base + offsetof(MotorState, ddq), m.ddq);
    img.put(base + offsetof(MotorState, tau_est), m.tau_est);
    img.put(base + offsetof(MotorState, q_raw), m.q_raw);
    img.put(base + offsetof(MotorState, dq_raw), m.dq_raw);
    img.put(base + offsetof(MotorState, ddq_raw), m.ddq_raw);
    img.put(base + offsetof(MotorState, temperature), m.temperature);
    img.put(base + offsetof(MotorState, lost), m.lost);
    img.put(base + offsetof(MotorState, reserve), m.reserve);
  }
  {
    using Bms = unitree_go_msg_dds__BmsState_;
    const size_t base = offsetof(LowState, bms_state);
    img.put(base + offsetof(Bms, version_high), s.bms_state.version_high);
    img.put(base + offsetof(Bms, version_low), s.bms_state.version_low);
    img.put(base + offsetof(Bms, status), s.bms_state.status);
    img.put(base + offsetof(Bms, soc), s.bms_state.soc);
    img.put(base + offsetof(Bms, current), s.bms_state.current);
    img.put(base + offsetof(Bms, cycle), s.bms_state.cycle);
    img.put(base + offsetof(Bms, bq_ntc), s.bms_state.bq_ntc);
    img.put(base + offsetof(Bms, mcu_ntc), s.bms_state.mcu_ntc);
    img.put(base + offsetof(Bms, cell_vol), s.bms_state.cell_vol);
  }
  S2C_PUT(img, LowState, s, foot_force);
  S2C_PUT(img, LowState, s, foot_force_est);
  S2C_PUT(img, LowState, s, tick);
  S2C_PUT(img, LowState, s, wireless_remote);
  S2C_PUT(img, LowState, s, bit_flag);
  S2C_PUT(img, LowState, s, adc_reel);
  S2C_PUT(img, LowState, s, temperature_ntc1);
  S2C_PUT(img, LowState, s, temperature_ntc2);
  S2C_PUT(img, LowState, s, power_v);
  S2C_PUT(img, LowState, s, power_a);
  S2C_PUT(img, LowState, s, fan_frequency);
  S2C_PUT(img, LowState, s, reserve);
  S2C_PUT(img, LowState, s, crc);
  return img.bytes;
}

#undef S2C_PUT

uint32_t frame_crc(const LowCmd& c) { return crc_of_words(natural_image(c), kLowCmdCrcWords); }
uint32_t frame_crc(const LowState& s) {
  return crc_of_words(natural_image(s), kLowStateCrcWords);
}

}  // namespace s2c::go2
