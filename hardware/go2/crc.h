// The CRC the Go2 firmware checks on every rt/lowcmd frame: CRC-32/MPEG-2
// (polynomial 0x04C11DB7, initial 0xFFFFFFFF, no reflection, no final XOR;
// check value 0x0376E6E7 for ASCII "123456789"), computed over the frame in
// its natural little-endian C layout taken as 32-bit words, each word fed
// most-significant bit first, over every word before `crc` (202 words for
// LowCmd_), with padding bytes zeroed. A frame whose CRC is wrong is dropped.
//
//   go2::seal(cmd);               // sets cmd.crc
//   bool ok = go2::crc_ok(cmd);   // what the robot (and DdsRobotPort) checks
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "hardware/go2/unitree_types.h"

namespace s2c::go2 {

// CRC-32/MPEG-2 of a byte string (bytes fed in order, MSB first); `crc` lets
// a computation continue over several pieces.
uint32_t crc32_mpeg2(const uint8_t* data, size_t n, uint32_t crc = 0xFFFFFFFFu);
// The same CRC over 32-bit words, each fed most-significant bit first (what
// the robot computes over a frame's little-endian words).
uint32_t crc32_mpeg2_words(const uint32_t* words, size_t n, uint32_t crc = 0xFFFFFFFFu);

// The frame as it lies in memory in the natural layout, field by field, with
// every padding byte zero (whatever the struct's own padding holds).
std::array<uint8_t, kLowCmdBytes> natural_image(const LowCmd& c);
std::array<uint8_t, kLowStateBytes> natural_image(const LowState& s);

// CRC over the first 202 (LowCmd_) / 294 (LowState_) words of the image.
uint32_t frame_crc(const LowCmd& c);
uint32_t frame_crc(const LowState& s);

// Writes the CRC into the frame / checks the frame's CRC.
inline void seal(LowCmd& c) { c.crc = frame_crc(c); }
inline void seal(LowState& s) { s.crc = frame_crc(s); }
inline bool crc_ok(const LowCmd& c) { return c.crc == frame_crc(c); }
inline bool crc_ok(const LowState& s) { return s.crc == frame_crc(s); }

}  // namespace s2c::go2
