// `s2c ckpt`: look inside a checkpoint and export it for other tools.
//
//   s2c ckpt inspect FILE                       entries, networks, normalizers, metadata, checksum
//   s2c ckpt export FILE --format npz --out F.npz
//
// The checkpoint format is described in backend/nn/checkpoint.h; loading
// checks everything (magic, lengths, types, the SHA-256 trailer), so a bad
// file is a one-line error naming the file and the entry, exit code 2.
//
// The .npz written by export is what numpy.savez writes: a zip archive
// (entries stored, no compression, CRC-32, no Zip64, so at most 65535 arrays
// and 4 GiB) of .npy files, format 1.0 (magic "\x93NUMPY", version 1 0, a
// little-endian u16 header length, then a Python-literal header
// {'descr': ..., 'fortran_order': ..., 'shape': (...), } padded with spaces to
// a multiple of 64 bytes and ending in '\n', then the raw little-endian data).
// Arrays, one per checkpoint entry, named as the entry ("seat0/actor/params"):
//   f32 / f64 / i64 / u64   '<f4' / '<f8' / '<i8' / '<u8' with the entry's shape
//   text                    a 0-d '<U' string when it is printable ASCII (tabs
//                           and newlines allowed), else its bytes as a 1-D '|u1'
// and, for each network stored with save_mlp (PREFIX/sizes, /activations,
// /params), its layers in numpy's orientation, so y = f_l(W x + b):
//   PREFIX/layerL/weight    float32 (outputs × inputs) of layer L
//   PREFIX/layerL/bias      float32 (outputs)
// (views of PREFIX/params: column-major W_l then b_l per layer, see
// backend/nn/mlp.h). docs/CHECKPOINTS.md shows a numpy forward pass;
// tests/app/test_ckpt.cpp checks one against s2c's.
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "app/commands.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/comm/mcap.h"
#include "backend/nn/checkpoint.h"

static_assert(std::endian::native == std::endian::little, "the checkpoint and .npy writers assume little-endian");

namespace s2c::app {
namespace {

using nn::Checkpoint;

struct CkptOptions {
  std::string file, format = "npz", out;
};

// --- zip (stored) and .npy -------------------------------------------------

void put16(std::string& s, uint32_t v) {
  s.push_back(char(v & 0xFF));
  s.push_back(char((v >> 8) & 0xFF));
}
void put32(std::string& s, uint32_t v) {
  put16(s, v & 0xFFFF);
  put16(s, v >> 16);
}

// A zip archive of stored (uncompressed) members, built in memory.
class ZipWriter {
 public:
  explicit ZipWriter(std::string path) : path_(std::move(path)) {}
  void add(const std::string& name, const std::string& data) {
    if (members_ == 0xFFFF) fail("more than 65535 arrays");
    if (data.size() > 0xFFFFFFFFull || out_.size() + data.size() + name.size() + 30 > 0xFFFFFFFFull)
      fail("larger than 4 GiB");
    const uint32_t crc = comm::mcap_crc32(data),  // zip's CRC-32 is MCAP's
                   offset = uint32_t(out_.size()), size = uint32_t(data.size());
    // Local file header; 1980-01-01 00:00 so equal inputs give equal files.
    put32(out_, 0x04034b50);
    put16(out_, 20);  // version needed: 2.0
    put16(out_, 0);   // flags
    put16(out_, 0);   // method: stored
    put16(out_, 0);   // time
    put16(out_, (0 << 9) | (1 << 5) | 1);  // date
    put32(out_, crc);
    put32(out_, size);
    put32(out_, size);
    put16(out_, uint32_t(name.size()));
    put16(out_, 0);  // extra length
    out_ += name;
    out_ += data;
    // Its central directory record.
    put32(dir_, 0x02014b50);
    put16(dir_, 20);  // version made by
    put16(dir_, 20);
    put16(dir_, 0);
    put16(dir_, 0);
    put16(dir_, 0);
    put16(dir_, (0 << 9) | (1 << 5) | 1);
    put32(dir_, crc);
    put32(dir_, size);
    put32(dir_, size);
    put16(dir_, uint32_t(name.size()));
    put16(dir_, 0);  // extra
    put16(dir_, 0);  // comment
    put16(dir_, 0);  // disk
    put16(dir_, 0);  // internal attributes
    put32(dir_, 0);  // external attributes
    put32(dir_, offset);
    dir_ += name;
    ++members_;
  }
  std::string finish() {
    if (out_.size() + dir_.size() + 22 > 0xFFFFFFFFull) fail("larger than 4 GiB");
    std::string z = out_;
    const uint32_t dir_offset = uint32_t(z.size());
    z += dir_;
    put32(z, 0x06054b50);
    put16(z, 0);
    put16(z, 0);
    put16(z, members_);
    put16(z, members_);
    put32(z, uint32_t(dir_.size()));
    put32(z, dir_offset);
    put16(z, 0);  // comment length
    return z;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(path_ + ": the .npz would be " + what + " (a zip without Zip64 cannot hold it)");
  }
  std::string path_, out_, dir_;
  uint32_t members_ = 0;
};

// One .npy file (format 1.0).
std::string npy(const std::string& descr, const std::vector<uint64_t>& shape, bool fortran, const void* data,
                size_t bytes) {
  std::string dims;
  for (uint64_t d : shape) dims += std::to_string(d) + ", ";
  if (shape.size() > 1) dims.resize(dims.size() - 2);  // "(3, 4)"; a 1-d shape keeps its comma: "(5,)"
  if (shape.size() == 1) dims.resize(dims.size() - 1);
  std::string header = "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") +
                       ", 'shape': (" + dims + "), }";
  const size_t pad = 64 - (10 + header.size() + 1) % 64;
  header.append(pad == 64 ? 0 : pad, ' ');
  header += '\n';
  std::string s = "\x93NUMPY";
  s.push_back(1);
  s.push_back(0);
  put16(s, uint32_t(header.size()));
  s += header;
  s.append(static_cast<const char*>(data), bytes);
  return s;
}

const char* descr(Checkpoint::Type t) {
  switch (t) {
    case Checkpoint::Type::f32: return "<f4";
    case Checkpoint::Type::f64: return "<f8";
    case Checkpoint::Type::i64: return "<i8";
    case Checkpoint::Type::u64: return "<u8";
    case Checkpoint::Type::text: return "";
  }
  return "";
}

bool printable_text(const std::string& t) {
  for (unsigned char c : t)
    if (!((c >= 0x20 && c < 0x7F) || c == '\n' || c == '\t')) return false;
  return true;
}

// The .npy of one checkpoint entry.
std::string entry_npy(const Checkpoint& ck, const std::string& name) {
  const Checkpoint::Type t = ck.type(name);
  const Checkpoint::Shape shape = ck.shape(name);
  switch (t) {
    case Checkpoint::Type::f32: {
      auto v = ck.f32(name);
      return npy(descr(t), shape, false, v.data(), v.size() * sizeof(float));
    }
    case Checkpoint::Type::f64: {
      auto v = ck.f64(name);
      return npy(descr(t), shape, false, v.data(), v.size() * sizeof(double));
    }
    case Checkpoint::Type::i64: {
      auto v = ck.i64(name);
      return npy(descr(t), shape, false, v.data(), v.size() * sizeof(int64_t));
    }
    case Checkpoint::Type::u64: {
      auto v = ck.u64(name);
      return npy(descr(t), shape, false, v.data(), v.size() * sizeof(uint64_t));
    }
    case Checkpoint::Type::text: {
      const std::string text = ck.text(name);
      if (!printable_text(text)) return npy("|u1", {text.size()}, false, text.data(), text.size());
      // numpy's str: UTF-32 code units; an empty string is one NUL, which numpy strips.
      std::vector<uint32_t> u(text.begin(), text.end());
      if (u.empty()) u.push_back(0);
      return npy("<U" + std::to_string(u.size()), {}, false, u.data(), u.size() * 4);
    }
  }
  return "";
}

// Prefixes of the networks (save_mlp) and normalizers (save_normalizer) in ck.
std::vector<std::string> prefixes_with(const Checkpoint& ck, const std::string& key,
                                       const std::vector<std::string>& others) {
  std::vector<std::string> out;
  for (const auto& n : ck.names()) {
    if (n.size() <= key.size() + 1 || n.compare(n.size() - key.size() - 1, std::string::npos, "/" + key) != 0)
      continue;
    const std::string p = n.substr(0, n.size() - key.size() - 1);
    bool all = true;
    for (const auto& o : others) all = all && ck.has(p + "/" + o);
    if (all) out.push_back(p);
  }
  return out;
}
std::vector<std::string> network_prefixes(const Checkpoint& ck) {
  return prefixes_with(ck, "sizes", {"activations", "params"});
}
std::vector<std::string> normalizer_prefixes(const Checkpoint& ck) {
  return prefixes_with(ck, "mean", {"var", "count", "config"});
}

void run_export(const CkptOptions& o) {
  const Checkpoint ck = Checkpoint::load(o.file);
  std::map<std::string, std::string> arrays;  // name -> .npy bytes
  for (const auto& n : ck.names()) arrays[n] = entry_npy(ck, n);
  for (const auto& p : network_prefixes(ck)) {
    const nn::Mlp net = nn::make_mlp(ck, p);  // validated: sizes, activations, finite parameters
    for (int l = 0; l < net.layers(); ++l) {
      const std::string w = p + "/layer" + std::to_string(l) + "/weight", b = p + "/layer" + std::to_string(l) + "/bias";
      if (arrays.count(w) || arrays.count(b))
        throw InputError(o.file + ": entry '" + w + "' exists, so the layer views of '" + p + "' cannot be added");
      // The weight is stored column-major: fortran_order keeps the bytes as they are.
      const auto W = net.weight(l);
      arrays[w] = npy("<f4", {uint64_t(W.rows()), uint64_t(W.cols())}, true, W.data(),
                      size_t(W.size()) * sizeof(float));
      const auto B = net.bias(l);
      arrays[b] = npy("<f4", {uint64_t(B.size())}, false, B.data(), size_t(B.size()) * sizeof(float));
    }
  }
  ZipWriter zip(o.out);
  for (const auto& [name, data] : arrays) zip.add(name + ".npy", data);
  write_file_atomic(o.out, zip.finish());
  std::printf("wrote %s: %zu arrays from %s\n", o.out.c_str(), arrays.size(), o.file.c_str());
}

// --- inspect -----------------------------------------------------------------

std::string hex(std::string_view raw) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (unsigned char c : raw) {
    s.push_back(d[c >> 4]);
    s.push_back(d[c & 15]);
  }
  return s;
}

std::string num(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

// A short rendering of an entry's values (texts, small arrays), or "".
std::string short_value(const Checkpoint& ck, const std::string& name) {
  const auto t = ck.type(name);
  if (t == Checkpoint::Type::text) {
    const std::string s = ck.text(name);
    if (s.size() <= 120 && printable_text(s) && s.find('\n') == std::string::npos) return "'" + s + "'";
    return "";
  }
  const auto shape = ck.shape(name);
  uint64_t n = 1;
  for (auto d : shape) n *= d;
  if (n > 8) return "";
  std::string s;
  auto add = [&](const std::string& v) { s += (s.empty() ? "" : ", ") + v; };
  if (t == Checkpoint::Type::f32)
    for (float v : ck.f32(name)) add(num(v));
  if (t == Checkpoint::Type::f64)
    for (double v : ck.f64(name)) add(num(v));
  if (t == Checkpoint::Type::i64)
    for (int64_t v : ck.i64(name)) add(std::to_string(v));
  if (t == Checkpoint::Type::u64)
    for (uint64_t v : ck.u64(name)) add(std::to_string(v));
  return "[" + s + "]";
}

size_t payload_bytes(const Checkpoint& ck, const std::string& name) {
  if (ck.type(name) == Checkpoint::Type::text) return ck.text(name).size();
  uint64_t n = 1;
  for (auto d : ck.shape(name)) n *= d;
  return size_t(n) * (ck.type(name) == Checkpoint::Type::f32 ? 4 : 8);
}

void run_inspect(const CkptOptions& o) {
  const std::string bytes = read_file(o.file);
  const Checkpoint ck = Checkpoint::parse(bytes, o.file);  // verifies the checksum
  const auto names = ck.names();
  std::printf("file: %s\n", o.file.c_str());
  std::printf("format: s2c checkpoint version %u, %zu entries, %zu bytes\n", Checkpoint::kVersion, names.size(),
              bytes.size());
  std::printf("checksum: sha256 %s (verified)\n", hex(std::string_view(bytes).substr(bytes.size() - 32)).c_str());

  // Policies (backend/policy/task_policy.h): PREFIX/method, /robot, /variant, /layout, /dims.
  std::set<std::string> shown;
  bool header = false;
  for (const auto& p : prefixes_with(ck, "dims", {"method", "robot", "variant", "layout", "actor/sizes"})) {
    const auto d = ck.i64(p + "/dims");
    if (d.size() != 4) continue;
    if (!header) std::printf("policies:\n");
    header = true;
    std::printf("  %s: method %s, robot %s, variant %s, layout %s, player %lld, obs %lld, actions %lld, "
                "iteration %lld\n",
                p.c_str(), ck.text(p + "/method").c_str(), ck.text(p + "/robot").c_str(),
                ck.text(p + "/variant").c_str(), ck.text(p + "/layout").c_str(), (long long)d[0], (long long)d[1],
                (long long)d[2], (long long)d[3]);
    for (const char* k : {"/method", "/robot", "/variant", "/layout", "/dims"}) shown.insert(p + k);
  }

  const auto nets = network_prefixes(ck);
  if (!nets.empty()) std::printf("networks:\n");
  for (const auto& p : nets) {
    const nn::MlpSpec s = nn::load_mlp_spec(ck, p);
    const auto sizes = s.sizes();
    std::printf("  %s: %s, %llu parameters\n", p.c_str(), s.describe().c_str(),
                (unsigned long long)ck.shape(p + "/params")[0]);
    for (int l = 0; l < s.layers(); ++l)
      std::printf("    layer %d: %d -> %d, %s\n", l, sizes[size_t(l)], sizes[size_t(l) + 1],
                  nn::activation_name(s.activation(l)));
  }
  const auto norms = normalizer_prefixes(ck);
  if (!norms.empty()) std::printf("normalizers:\n");
  for (const auto& p : norms) {
    const auto count = ck.f64(p + "/count"), config = ck.f64(p + "/config");
    if (count.size() != 1 || config.size() != 2)
      throw InputError(o.file + ": entry '" + p + (count.size() != 1 ? "/count" : "/config") +
                       "': has the wrong size for a normalizer");
    std::printf("  %s: dim %llu, count %s, clip %s, eps %s\n", p.c_str(),
                (unsigned long long)ck.shape(p + "/mean")[0], num(count[0]).c_str(), num(config[0]).c_str(),
                num(config[1]).c_str());
  }
  // Metadata: the remaining short texts and small arrays.
  header = false;
  for (const auto& n : names) {
    if (shown.count(n)) continue;
    bool part = false;
    for (const auto& p : nets) part = part || n.rfind(p + "/", 0) == 0;
    for (const auto& p : norms) part = part || n.rfind(p + "/", 0) == 0;
    if (part) continue;
    const std::string v = short_value(ck, n);
    if (v.empty()) continue;
    if (!header) std::printf("metadata:\n");
    header = true;
    std::printf("  %s = %s\n", n.c_str(), v.c_str());
  }
  std::printf("entries:\n");
  for (const auto& n : names)
    std::printf("  %-40s %-7s %-14s %zu bytes\n", n.c_str(), Checkpoint::type_name(ck.type(n)),
                ck.type(n) == Checkpoint::Type::text ? "-" : nn::shape_string(ck.shape(n)).c_str(),
                payload_bytes(ck, n));
}

}  // namespace

void add_ckpt_command(CLI::App& app) {
  auto* ckpt = app.add_subcommand("ckpt", "Inspect a checkpoint or export it (numpy .npz)");
  ckpt->require_subcommand(1);
  auto o = std::make_shared<CkptOptions>();

  auto* inspect = ckpt->add_subcommand(
      "inspect", "Print a checkpoint's networks (layers, sizes, activations), normalizers, metadata, "
                 "entries and checksum");
  inspect->add_option("file", o->file, "checkpoint file (.ckpt)")->required();
  inspect->callback([o] { run_inspect(*o); });

  auto* exp = ckpt->add_subcommand(
      "export", "Write a checkpoint's entries, and each network's layers as weight/bias arrays, to a file "
                "other tools read");
  exp->add_option("file", o->file, "checkpoint file (.ckpt)")->required();
  exp->add_option("--format", o->format, "output format (npz: numpy's savez layout)")
      ->check(CLI::IsMember({"npz"}))
      ->default_val("npz");
  exp->add_option("--out", o->out, "output file (written atomically)")->required();
  exp->callback([o] { run_export(*o); });
}

}  // namespace s2c::app
