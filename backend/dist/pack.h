// Byte formats that travel between ranks (backend/dist/dist.h): a folder as
// one blob, and small messages as a sequence of fields. No MPI here.
//
// A folder pack is "s2cpack1\n", then per regular file (sorted by relative
// path, '/' separated): u64 path length, path, u64 size, bytes; integers are
// little-endian. Unpacking checks every length and path (no absolute path,
// no "..", no empty component) and throws std::runtime_error naming the
// first problem, so a damaged or hostile blob writes nothing outside `dir`.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace s2c::dist {

// Every regular file under `dir` (recursively). A missing folder packs to
// an empty pack. `skip`: relative paths left out.
std::string pack_dir(const std::string& dir, const std::vector<std::string>& skip = {});
// The files `rel` (paths relative to `dir`) as a pack, in the given order.
std::string pack_files(const std::string& dir, const std::vector<std::string>& rel);
// Writes the pack's files under `dir` (made as needed; files there that the
// pack does not name are left alone). Returns the number of files.
int unpack_dir(std::string_view pack, const std::string& dir);
// The relative paths a pack holds, in order (validates like unpack_dir).
std::vector<std::string> pack_paths(std::string_view pack);

// Fields of a small message: integers, doubles and strings in order.
class Writer {
 public:
  Writer& u64(uint64_t x);
  Writer& i64(int64_t x) { return u64(uint64_t(x)); }
  Writer& f64(double x);
  Writer& str(std::string_view s);
  const std::string& bytes() const { return b_; }

 private:
  std::string b_;
};

// Reads what a Writer wrote, field by field; std::runtime_error ("dist:
// message ...: truncated") past the end.
class Reader {
 public:
  Reader(std::string_view b, std::string what) : b_(b), what_(std::move(what)) {}
  uint64_t u64();
  int64_t i64() { return int64_t(u64()); }
  double f64();
  std::string str();
  bool done() const { return pos_ == b_.size(); }

 private:
  std::string_view take(size_t n);
  std::string_view b_;
  size_t pos_ = 0;
  std::string what_;
};

}  // namespace s2c::dist
