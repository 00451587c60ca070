// Checkpoint files: a versioned container of named arrays and texts, plus
// helpers that store networks, normalizers, optimizer and RNG state in it.
//
// File layout (little-endian), version 1:
//   "S2CCKPT\0"  u32 version  u32 0  u64 entry_count
//   per entry:   u32 name_len  name  u8 type  u8 ndim  u16 0  u64 dims[ndim]
//                u64 payload_bytes  payload (the elements in the order given to put_*)
//   SHA-256 (32 raw bytes) of everything before it.
// Entries are written sorted by name, so equal contents give equal files.
// Names are 1..1024 printable ASCII characters; by convention "prefix/field".
//
// Loading checks, in order: magic, version, every length against the bytes
// left (so adversarial input cannot cause huge allocations or reads past the
// end), type codes, dims × element size = payload size, duplicate names, no
// trailing bytes, then the checksum. Any failure, and any later type or shape
// mismatch in get/read functions, throws s2c::InputError with one line naming
// the file and the entry. save() writes atomically (write_file_atomic).
//
// Networks (load_mlp_spec / make_mlp), checked before anything is allocated:
// 2..kMaxMlpLayers+1 widths, each in 1..kMaxMlpWidth; the parameter count
// they imply at most kMaxMlpParams; and prefix/params a float32 entry of
// exactly that many elements. The parameters must therefore already be in the
// file, so a network never takes more than about twice the bytes its entry
// carries (parameters and gradients). load_mlp rejects any NaN or infinite
// parameter, naming the entry and the index; the network is left unchanged.
// Normalizer statistics must be finite (variances >= 0).
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "backend/base/rng.h"
#include "backend/nn/mlp.h"
#include "backend/nn/normalizer.h"
#include "backend/nn/optim.h"

namespace s2c::nn {

class Checkpoint {
 public:
  enum class Type : uint8_t { f32 = 1, f64 = 2, i64 = 3, u64 = 4, text = 5 };
  using Shape = std::vector<uint64_t>;
  static constexpr uint32_t kVersion = 1;

  Checkpoint() = default;

  // Adds or replaces an entry. shape empty: {data.size()}; otherwise its
  // product must equal data.size() (std::invalid_argument if not, or for a bad name).
  void put_f32(const std::string& name, std::span<const float> data, Shape shape = {});
  void put_f64(const std::string& name, std::span<const double> data, Shape shape = {});
  void put_i64(const std::string& name, std::span<const int64_t> data, Shape shape = {});
  void put_u64(const std::string& name, std::span<const uint64_t> data, Shape shape = {});
  void put_text(const std::string& name, std::string_view text);

  bool has(const std::string& name) const { return entries_.count(name) != 0; }
  std::vector<std::string> names() const;
  // Type and shape of an entry (InputError when missing).
  Type type(const std::string& name) const;
  Shape shape(const std::string& name) const;

  // Whole entries; InputError when missing or of another type.
  std::vector<float> f32(const std::string& name) const;
  std::vector<double> f64(const std::string& name) const;
  std::vector<int64_t> i64(const std::string& name) const;
  std::vector<uint64_t> u64(const std::string& name) const;
  std::string text(const std::string& name) const;
  // Copies an entry into out after checking its type and that its shape is
  // exactly `shape` (InputError naming both shapes otherwise).
  void read_f32(const std::string& name, std::span<float> out, const Shape& shape) const;
  void read_f64(const std::string& name, std::span<double> out, const Shape& shape) const;

  // The file bytes (header, entries, checksum).
  std::string serialize() const;
  // Parses file bytes; `source` names the file in error messages.
  static Checkpoint parse(std::string_view bytes, const std::string& source);
  // Atomic write to path.
  void save(const std::string& path) const;
  // Reads and parses path (InputError when unreadable or invalid).
  static Checkpoint load(const std::string& path);
  // Where this checkpoint was loaded from ("" when built in memory).
  const std::string& source() const { return source_; }

  static const char* type_name(Type t);

 private:
  struct Entry {
    Type type = Type::f32;
    Shape shape;
    std::string bytes;  // payload
  };
  void put(const std::string& name, Type type, const void* data, size_t count, size_t elem, Shape shape);
  const Entry& get(const std::string& name, Type type) const;
  [[noreturn]] void fail(const std::string& name, const std::string& what) const;
  std::map<std::string, Entry> entries_;
  std::string source_;
};

// "[62,512]"
std::string shape_string(const Checkpoint::Shape& s);

// --- helpers: one object under a name prefix -------------------------------

// Bounds on a stored network (see the file comment).
inline constexpr int kMaxMlpLayers = 64;
inline constexpr int64_t kMaxMlpWidth = 65536;
inline constexpr uint64_t kMaxMlpParams = uint64_t(1) << 28;  // 1 GiB of float32

// prefix/sizes (i64), prefix/activations (text "elu,elu,identity"), prefix/params (f32).
void save_mlp(Checkpoint& ck, const std::string& prefix, const Mlp& net);
// Loads the parameters into an existing network; its sizes and activations
// must equal the stored ones and every parameter must be finite (InputError
// naming the entry otherwise).
void load_mlp(const Checkpoint& ck, const std::string& prefix, Mlp& net);
// The stored network shape (validated against the bounds above and the
// size of prefix/params, without allocating the network).
MlpSpec load_mlp_spec(const Checkpoint& ck, const std::string& prefix);
// A new network with the stored shape and parameters.
Mlp make_mlp(const Checkpoint& ck, const std::string& prefix);

// prefix/count, prefix/mean, prefix/var, prefix/config = [clip, eps] (f64).
void save_normalizer(Checkpoint& ck, const std::string& prefix, const RunningNormalizer& norm);
// Restores count, mean, var (dimension must match); clip and eps stay as
// constructed; the frozen flag is untouched.
void load_normalizer(const Checkpoint& ck, const std::string& prefix, RunningNormalizer& norm);
// A new normalizer of `dim` dimensions with the stored clip and eps, then the
// stored statistics: the same normalization that was saved.
RunningNormalizer make_normalizer(const Checkpoint& ck, const std::string& prefix, int dim);

// prefix/m, prefix/v (f32), prefix/step (i64), prefix/config = [lr, β₁, β₂, eps, wd] (f64).
void save_adam(Checkpoint& ck, const std::string& prefix, const Adam& opt);
// Restores m, v and the step count (size must match); with restore_config
// also lr, betas, eps and weight decay.
void load_adam(const Checkpoint& ck, const std::string& prefix, Adam& opt, bool restore_config = false);

// The four state words of an Rng (u64 [4]) under `name`.
void save_rng(Checkpoint& ck, const std::string& name, const Rng& rng);
void load_rng(const Checkpoint& ck, const std::string& name, Rng& rng);

}  // namespace s2c::nn
