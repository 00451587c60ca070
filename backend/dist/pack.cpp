#include "backend/dist/pack.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "backend/base/fileio.h"

namespace s2c::dist {
namespace {

namespace fs = std::filesystem;
constexpr std::string_view kMagic = "s2cpack1\n";

void put_u64(std::string& b, uint64_t x) {
  for (int i = 0; i < 8; ++i) b.push_back(char((x >> (8 * i)) & 0xff));
}

bool safe_relative(const std::string& p) {
  if (p.empty() || p.front() == '/' || p.back() == '/') return false;
  size_t start = 0;
  while (start <= p.size()) {
    size_t end = p.find('/', start);
    if (end == std::string::npos) end = p.size();
    const std::string_view part(p.data() + start, end - start);
    if (part.empty() || part == "." || part == "..") return false;
    start = end + 1;
  }
  return p.find('\0') == std::string::npos;
}

// Walks a pack, calling f(path, bytes) per file after validating it.
template <class F>
void walk(std::string_view pack, F&& f) {
  Reader r(pack.substr(std::min(pack.size(), kMagic.size())), "folder pack");
  if (pack.substr(0, kMagic.size()) != kMagic) throw std::runtime_error("dist: folder pack: bad header");
  while (!r.done()) {
    std::string path = r.str();
    if (!safe_relative(path)) throw std::runtime_error("dist: folder pack: bad path '" + path + "'");
    std::string data = r.str();
    f(path, data);
  }
}

}  // namespace

std::string pack_dir(const std::string& dir, const std::vector<std::string>& skip) {
  std::vector<std::string> files;
  if (fs::is_directory(dir))
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (e.is_regular_file()) {
        std::string rel = fs::relative(e.path(), dir).generic_string();
        if (std::find(skip.begin(), skip.end(), rel) == skip.end()) files.push_back(rel);
      }
  std::sort(files.begin(), files.end());
  return pack_files(dir, files);
}

std::string pack_files(const std::string& dir, const std::vector<std::string>& rel) {
  Writer w;
  for (const auto& f : rel) {
    if (!safe_relative(f)) throw std::runtime_error("dist: pack_files: bad path '" + f + "'");
    w.str(f).str(read_file(dir + "/" + f));
  }
  return std::string(kMagic) + w.bytes();
}

int unpack_dir(std::string_view pack, const std::string& dir) {
  pack_paths(pack);  // all or nothing: validate the whole pack first
  int n = 0;
  make_dirs(dir);
  walk(pack, [&](const std::string& path, const std::string& data) {
    const fs::path p = fs::path(dir) / path;
    make_dirs(p.parent_path().string());
    write_file_atomic(p.string(), data);
    ++n;
  });
  return n;
}

std::vector<std::string> pack_paths(std::string_view pack) {
  std::vector<std::string> out;
  walk(pack, [&](const std::string& path, const std::string&) { out.push_back(path); });
  return out;
}

Writer& Writer::u64(uint64_t x) {
  put_u64(b_, x);
  return *this;
}

Writer& Writer::f64(double x) {
  uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return u64(u);
}

Writer& Writer::str(std::string_view s) {
  u64(s.size());
  b_.append(s.data(), s.size());
  return *this;
}

std::string_view Reader::take(size_t n) {
  if (n > b_.size() - pos_) throw std::runtime_error("dist: message " + what_ + ": truncated");
  std::string_view s = b_.substr(pos_, n);
  pos_ += n;
  return s;
}

uint64_t Reader::u64() {
  std::string_view s = take(8);
  uint64_t x = 0;
  for (int i = 0; i < 8; ++i) x |= uint64_t(uint8_t(s[size_t(i)])) << (8 * i);
  return x;
}

double Reader::f64() {
  uint64_t u = u64();
  double x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

std::string Reader::str() {
  const uint64_t n = u64();
  return std::string(take(size_t(n)));
}

}  // namespace s2c::dist
