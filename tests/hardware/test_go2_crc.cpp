// The CRC the Go2 firmware checks on rt/lowcmd: the catalogue check value,
// the word-wise feeding, padding that must not count, and a hand-built frame
// whose CRC was pinned by an independent bit-by-bit implementation.
#include <gtest/gtest.h>

#include <cstring>

#include "hardware/go2/crc.h"
#include "hardware/go2/frames.h"

using namespace s2c::go2;

namespace {

// Bit by bit, the textbook way, over 32-bit words fed MSB first: independent
// of the table-driven implementation under test.
uint32_t reference_word_crc(const uint8_t* img, size_t words) {
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t w = 0; w < words; ++w) {
    uint32_t word = uint32_t(img[4 * w]) | uint32_t(img[4 * w + 1]) << 8 |
                    uint32_t(img[4 * w + 2]) << 16 | uint32_t(img[4 * w + 3]) << 24;
    for (int bit = 31; bit >= 0; --bit) {
      uint32_t top = crc >> 31, d = (word >> bit) & 1u;
      crc <<= 1;
      if (top ^ d) crc ^= 0x04C11DB7u;
    }
  }
  return crc;
}

// The frame of tests/hardware (also built in Python for the pinned value):
// header, sn {1, 2}, version {3, 4}, bandwidth 0x1234, slots 0-11 with
// q = s/8 - 0.5, dq = s/64, tau = s/2 - 1, kp = 20 + s, kd = 0.5 + s/4 (all
// exact in binary, so no rounding or FMA contraction can change the bytes),
// idle slots 12-19, bms off 1, wireless_remote[i] = i, led[0] = 7, fan {1, 2},
// reserve 0xDEADBEEF. `fill` is the byte the struct's memory starts with.
LowCmd hand_built(uint8_t fill) {
  LowCmd c;
  std::memset(&c, fill, sizeof c);
  c.head[0] = 0xFE;
  c.head[1] = 0xEF;
  c.level_flag = 0xFF;
  c.frame_reserve = 0;
  c.sn[0] = 1;
  c.sn[1] = 2;
  c.version[0] = 3;
  c.version[1] = 4;
  c.bandwidth = 0x1234;
  for (int s = 0; s < 20; ++s) {
    MotorCmd& m = c.motor_cmd[s];
    m.mode = 1;
    if (s < 12) {
      m.q = float(0.125 * s - 0.5);
      m.dq = float(s / 64.0);
      m.tau = float(0.5 * s - 1.0);
      m.kp = float(20.0 + s);
      m.kd = float(0.5 + 0.25 * s);
    } else {
      m.q = 2.146e9f;
      m.dq = 16000.0f;
      m.tau = m.kp = m.kd = 0;
    }
    m.reserve[0] = m.reserve[1] = m.reserve[2] = 0;
  }
  c.bms_cmd.off = 1;
  c.bms_cmd.reserve[0] = c.bms_cmd.reserve[1] = c.bms_cmd.reserve[2] = 0;
  for (int i = 0; i < 40; ++i) c.wireless_remote[i] = uint8_t(i);
  std::memset(c.led, 0, sizeof c.led);
  c.led[0] = 7;
  c.fan[0] = 1;
  c.fan[1] = 2;
  c.gpio = 0;
  c.reserve = 0xDEADBEEFu;
  c.crc = 0;
  return c;
}

}  // namespace

TEST(Go2Crc, CatalogueCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc32_mpeg2(reinterpret_cast<const uint8_t*>(s), 9), 0x0376E6E7u);
  // Split in two pieces: the running value continues the computation.
  uint32_t part = crc32_mpeg2(reinterpret_cast<const uint8_t*>(s), 4);
  EXPECT_EQ(crc32_mpeg2(reinterpret_cast<const uint8_t*>(s) + 4, 5, part), 0x0376E6E7u);
}

TEST(Go2Crc, WordsAreFedMostSignificantByteFirst) {
  // "1234" "5678" as big-endian words equal the byte string "12345678".
  const uint32_t words[2] = {0x31323334u, 0x35363738u};
  EXPECT_EQ(crc32_mpeg2_words(words, 2),
            crc32_mpeg2(reinterpret_cast<const uint8_t*>("12345678"), 8));
}

TEST(Go2Crc, HandBuiltLowCmdMatchesPinnedValue) {
  LowCmd c = hand_built(0);
  // 0xEEF39636: the same frame built byte by byte in Python (struct.pack at
  // the reference offsets) and fed bit by bit through the word CRC.
  EXPECT_EQ(frame_crc(c), 0xEEF39636u);
  auto img = natural_image(c);
  EXPECT_EQ(frame_crc(c), reference_word_crc(img.data(), 202));
}

TEST(Go2Crc, PaddingDoesNotCount) {
  // The same fields in memory that started as 0xAA: every padding byte holds
  // 0xAA, and the CRC must not see it.
  LowCmd dirty = hand_built(0xAA);
  const auto* raw = reinterpret_cast<const uint8_t*>(&dirty);
  EXPECT_EQ(raw[22], 0xAA) << "the byte after bandwidth is padding";
  EXPECT_EQ(raw[24 + 1], 0xAA) << "bytes 1-3 of a MotorCmd_ are padding";
  EXPECT_EQ(frame_crc(dirty), 0xEEF39636u);
  auto img = natural_image(dirty);
  EXPECT_EQ(img[22], 0);
  EXPECT_EQ(img[23], 0);
  EXPECT_EQ(img[803], 0) << "the byte after gpio is padding";
}

TEST(Go2Crc, EveryFieldCountsButTheCrcItself) {
  const LowCmd base = hand_built(0);
  const uint32_t crc = frame_crc(base);
  LowCmd c = base;
  c.motor_cmd[11].kd += 0.25f;
  EXPECT_NE(frame_crc(c), crc);
  c = base;
  c.reserve ^= 1u;  // the last word the CRC covers
  EXPECT_NE(frame_crc(c), crc);
  c = base;
  c.head[0] = 0xFF;  // the first byte
  EXPECT_NE(frame_crc(c), crc);
  c = base;
  c.crc = 0x12345678u;
  EXPECT_EQ(frame_crc(c), crc);
}

TEST(Go2Crc, SealAndCheck) {
  LowCmd c = hand_built(0);
  EXPECT_FALSE(crc_ok(c));
  seal(c);
  EXPECT_EQ(c.crc, 0xEEF39636u);
  EXPECT_TRUE(crc_ok(c));
  c.motor_cmd[0].q = 0.3f;
  EXPECT_FALSE(crc_ok(c));
}

TEST(Go2Crc, LowStateCrcCoversItsFirst294Words) {
  LowState s;
  std::memset(&s, 0, sizeof s);
  s.tick = 42;
  seal(s);
  auto img = natural_image(s);
  EXPECT_EQ(s.crc, reference_word_crc(img.data(), 294));
  LowState t = s;
  t.reserve = 1;  // the last covered word
  EXPECT_NE(frame_crc(t), s.crc);
}
