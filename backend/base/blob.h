// Byte blobs of plain values, for exact snapshots (environment state in resume
// checkpoints). The reader checks every length: a short or corrupt blob is a
// std::runtime_error, never a read past the end.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace s2c {

class BlobWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void put_array(const T* p, size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<uint64_t>(n);
    if (n > 0) bytes_.append(reinterpret_cast<const char*>(p), n * sizeof(T));
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    put_array(v.data(), v.size());
  }
  const std::string& bytes() const { return bytes_; }
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

class BlobReader {
 public:
  BlobReader(const char* data, size_t size) : p_(data), end_(data + size) {}
  explicit BlobReader(const std::string& s) : BlobReader(s.data(), s.size()) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
    return v;
  }
  // Reads an array written by put_array into exactly n elements.
  template <class T>
  void get_array(T* out, size_t n) {
    uint64_t m = get<uint64_t>();
    if (m != n) throw std::runtime_error("snapshot: array of " + std::to_string(m) +
                                         " elements where " + std::to_string(n) + " were expected");
    need(n * sizeof(T));
    if (n > 0) std::memcpy(out, p_, n * sizeof(T));  // (out may be null when n is 0)
    p_ += n * sizeof(T);
  }
  template <class T>
  void get_vector(std::vector<T>& v) {
    uint64_t m = get<uint64_t>();
    if (m > uint64_t(end_ - p_) / (sizeof(T) ? sizeof(T) : 1))
      throw std::runtime_error("snapshot: truncated");
    v.resize(m);
    if (m > 0) std::memcpy(v.data(), p_, m * sizeof(T));
    p_ += m * sizeof(T);
  }
  bool done() const { return p_ == end_; }

 private:
  void need(size_t n) const {
    if (size_t(end_ - p_) < n) throw std::runtime_error("snapshot: truncated");
  }
  const char* p_;
  const char* end_;
};

}  // namespace s2c
