// Shared helpers of the fuzz targets (tests/fuzz/README.md): a reader that
// takes typed values off the fuzzer's bytes, a scratch folder per process,
// and the rule every target follows for rejected input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace s2c::fuzz {

// Consumes the input front to back; past the end every value is zero/empty,
// so a short input is still a valid (if boring) program.
class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : p_(data), n_(size) {}
  bool empty() const { return n_ == 0; }
  size_t left() const { return n_; }
  uint8_t u8() {
    if (n_ == 0) return 0;
    --n_;
    return *p_++;
  }
  uint16_t u16() { return uint16_t(u8() | (uint16_t(u8()) << 8)); }
  uint32_t u32() { return uint32_t(u16()) | (uint32_t(u16()) << 16); }
  // A float from 4 raw bytes (NaN, infinities and denormals included).
  float f32() {
    uint32_t w = u32();
    float f;
    std::memcpy(&f, &w, sizeof f);
    return f;
  }
  // Up to n bytes (fewer at the end of the input).
  std::string_view bytes(size_t n) {
    if (n > n_) n = n_;
    std::string_view v(reinterpret_cast<const char*>(p_), n);
    p_ += n;
    n_ -= n;
    return v;
  }
  // A length-prefixed chunk: u16 length, then that many bytes.
  std::string_view chunk() { return bytes(u16()); }
  std::string_view rest() { return bytes(n_); }

 private:
  const uint8_t* p_;
  size_t n_;
};

// This process's scratch folder (created on first use under /dev/shm when it
// exists, else the temp directory; removed when the process exits).
const std::string& scratch_dir();
// Writes bytes to path (truncating); aborts when it cannot (a broken fuzz
// harness must not look like rejected input).
void write_bytes(const std::string& path, std::string_view bytes);
// Removes everything inside path (not path itself).
void clear_dir(const std::string& path);

}  // namespace s2c::fuzz
