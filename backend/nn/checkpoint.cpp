#include "backend/nn/checkpoint.h"

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/hash.h"

static_assert(std::endian::native == std::endian::little, "checkpoint I/O assumes a little-endian host");

namespace s2c::nn {

namespace {

constexpr char kMagic[8] = {'S', '2', 'C', 'C', 'K', 'P', 'T', '\0'};
constexpr size_t kHeaderBytes = 24;
constexpr size_t kDigestBytes = 32;
constexpr size_t kMaxName = 1024;
constexpr unsigned kMaxDims = 8;
// Smallest possible entry: name_len, 1-byte name, type, ndim, pad, payload_bytes.
constexpr size_t kMinEntryBytes = 4 + 1 + 1 + 1 + 2 + 8;

size_t elem_size(Checkpoint::Type t) {
  switch (t) {
    case Checkpoint::Type::f32: return 4;
    case Checkpoint::Type::f64:
    case Checkpoint::Type::i64:
    case Checkpoint::Type::u64: return 8;
    case Checkpoint::Type::text: return 1;
  }
  return 0;
}

bool valid_type(uint8_t t) { return t >= 1 && t <= 5; }

bool printable_name(std::string_view n) {
  if (n.empty() || n.size() > kMaxName) return false;
  for (unsigned char c : n)
    if (c < 0x20 || c > 0x7e) return false;
  return true;
}

// For messages: printable, at most 80 characters.
std::string quoted(std::string_view s) {
  std::string out;
  for (unsigned char c : s.substr(0, 80)) {
    if (c >= 0x20 && c < 0x7f) {
      out += char(c);
    } else {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      out += b;
    }
  }
  if (s.size() > 80) out += "...";
  return out;
}

template <class U>
void append(std::string& out, U v) {
  char b[sizeof(U)];
  std::memcpy(b, &v, sizeof(U));
  out.append(b, sizeof(U));
}

// Bounds-checked reader over the entry region.
class Reader {
 public:
  Reader(std::string_view data, size_t pos, size_t end, const std::string& source)
      : data_(data), pos_(pos), end_(end), source_(source) {}
  size_t left() const { return end_ - pos_; }
  size_t pos() const { return pos_; }
  template <class U>
  U read(const std::string& where, const char* field) {
    need(sizeof(U), where, field);
    U v;
    std::memcpy(&v, data_.data() + pos_, sizeof(U));
    pos_ += sizeof(U);
    return v;
  }
  std::string_view bytes(size_t n, const std::string& where, const char* field) {
    need(n, where, field);
    std::string_view s = data_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InputError(source_ + ": " + where + ": " + what);
  }

 private:
  void need(size_t n, const std::string& where, const char* field) const {
    if (n > left()) {
      std::ostringstream s;
      s << field << " needs " << n << " bytes at offset " << pos_ << " but only " << left()
        << " remain before the checksum (file truncated or corrupt)";
      fail(where, s.str());
    }
  }
  std::string_view data_;
  size_t pos_, end_;
  const std::string& source_;
};

}  // namespace

std::string shape_string(const Checkpoint::Shape& s) {
  std::string out = "[";
  for (size_t i = 0; i < s.size(); ++i) {
    if (i) out += ',';
    out += std::to_string(s[i]);
  }
  out += ']';
  return out;
}

const char* Checkpoint::type_name(Type t) {
  switch (t) {
    case Type::f32: return "float32";
    case Type::f64: return "float64";
    case Type::i64: return "int64";
    case Type::u64: return "uint64";
    case Type::text: return "text";
  }
  return "?";
}

void Checkpoint::put(const std::string& name, Type type, const void* data, size_t count, size_t elem, Shape shape) {
  if (!printable_name(name))
    throw std::invalid_argument("s2c::nn::Checkpoint: entry name must be 1..1024 printable ASCII characters: '" +
                                quoted(name) + "'");
  if (shape.empty()) shape = {uint64_t(count)};
  if (shape.size() > kMaxDims) throw std::invalid_argument("s2c::nn::Checkpoint: more than 8 dimensions: " + name);
  uint64_t product = 1;
  for (uint64_t d : shape) product *= d;
  if (product != count)
    throw std::invalid_argument("s2c::nn::Checkpoint: shape " + shape_string(shape) + " does not hold " +
                                std::to_string(count) + " elements: " + name);
  Entry e;
  e.type = type;
  e.shape = std::move(shape);
  e.bytes.assign(static_cast<const char*>(data), count * elem);
  entries_[name] = std::move(e);
}

void Checkpoint::put_f32(const std::string& name, std::span<const float> d, Shape s) {
  put(name, Type::f32, d.data(), d.size(), 4, std::move(s));
}
void Checkpoint::put_f64(const std::string& name, std::span<const double> d, Shape s) {
  put(name, Type::f64, d.data(), d.size(), 8, std::move(s));
}
void Checkpoint::put_i64(const std::string& name, std::span<const int64_t> d, Shape s) {
  put(name, Type::i64, d.data(), d.size(), 8, std::move(s));
}
void Checkpoint::put_u64(const std::string& name, std::span<const uint64_t> d, Shape s) {
  put(name, Type::u64, d.data(), d.size(), 8, std::move(s));
}
void Checkpoint::put_text(const std::string& name, std::string_view t) {
  put(name, Type::text, t.data(), t.size(), 1, {});
}

std::vector<std::string> Checkpoint::names() const {
  std::vector<std::string> n;
  for (const auto& [k, e] : entries_) n.push_back(k);
  return n;
}

void Checkpoint::fail(const std::string& name, const std::string& what) const {
  throw InputError((source_.empty() ? std::string("checkpoint") : source_) + ": entry '" + quoted(name) +
                   "': " + what);
}

const Checkpoint::Entry& Checkpoint::get(const std::string& name, Type type) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) fail(name, "missing");
  if (it->second.type != type)
    fail(name, std::string("has type ") + type_name(it->second.type) + ", expected " + type_name(type));
  return it->second;
}

Checkpoint::Type Checkpoint::type(const std::string& name) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) fail(name, "missing");
  return it->second.type;
}

Checkpoint::Shape Checkpoint::shape(const std::string& name) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) fail(name, "missing");
  return it->second.shape;
}

namespace {
template <class U>
std::vector<U> decode(const std::string& bytes) {
  std::vector<U> v(bytes.size() / sizeof(U));
  if (!v.empty()) std::memcpy(v.data(), bytes.data(), v.size() * sizeof(U));
  return v;
}
}  // namespace

std::vector<float> Checkpoint::f32(const std::string& name) const { return decode<float>(get(name, Type::f32).bytes); }
std::vector<double> Checkpoint::f64(const std::string& name) const {
  return decode<double>(get(name, Type::f64).bytes);
}
std::vector<int64_t> Checkpoint::i64(const std::string& name) const {
  return decode<int64_t>(get(name, Type::i64).bytes);
}
std::vector<uint64_t> Checkpoint::u64(const std::string& name) const {
  return decode<uint64_t>(get(name, Type::u64).bytes);
}
std::string Checkpoint::text(const std::string& name) const { return get(name, Type::text).bytes; }

void Checkpoint::read_f32(const std::string& name, std::span<float> out, const Shape& shape) const {
  const Entry& e = get(name, Type::f32);
  if (e.shape != shape) fail(name, "has shape " + shape_string(e.shape) + ", expected " + shape_string(shape));
  if (out.size() * 4 != e.bytes.size()) fail(name, "size does not match the destination");
  if (!out.empty()) std::memcpy(out.data(), e.bytes.data(), e.bytes.size());
}

void Checkpoint::read_f64(const std::string& name, std::span<double> out, const Shape& shape) const {
  const Entry& e = get(name, Type::f64);
  if (e.shape != shape) fail(name, "has shape " + shape_string(e.shape) + ", expected " + shape_string(shape));
  if (out.size() * 8 != e.bytes.size()) fail(name, "size does not match the destination");
  if (!out.empty()) std::memcpy(out.data(), e.bytes.data(), e.bytes.size());
}

std::string Checkpoint::serialize() const {
  std::string out(kMagic, sizeof kMagic);
  append<uint32_t>(out, kVersion);
  append<uint32_t>(out, 0);
  append<uint64_t>(out, entries_.size());
  for (const auto& [name, e] : entries_) {
    append<uint32_t>(out, uint32_t(name.size()));
    out += name;
    append<uint8_t>(out, uint8_t(e.type));
    append<uint8_t>(out, uint8_t(e.shape.size()));
    append<uint16_t>(out, 0);
    for (uint64_t d : e.shape) append<uint64_t>(out, d);
    append<uint64_t>(out, e.bytes.size());
    out += e.bytes;
  }
  out += sha256_raw(out);
  return out;
}

Checkpoint Checkpoint::parse(std::string_view bytes, const std::string& source) {
  auto header_fail = [&](const std::string& what) -> void { throw InputError(source + ": " + what); };
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    header_fail("not an s2c checkpoint (bad magic bytes)");
  if (bytes.size() < kHeaderBytes + kDigestBytes)
    header_fail("checkpoint header truncated (" + std::to_string(bytes.size()) + " bytes)");
  uint32_t version, reserved;
  uint64_t count;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&reserved, bytes.data() + 12, 4);
  std::memcpy(&count, bytes.data() + 16, 8);
  if (version != kVersion)
    header_fail("checkpoint version " + std::to_string(version) + " is not supported (this build reads version " +
                std::to_string(kVersion) + ")");
  if (reserved != 0) header_fail("checkpoint header: reserved field is " + std::to_string(reserved) + ", expected 0");
  const size_t end = bytes.size() - kDigestBytes;
  if (count > (end - kHeaderBytes) / kMinEntryBytes)
    header_fail("checkpoint header: entry count " + std::to_string(count) + " cannot fit in " +
                std::to_string(bytes.size()) + " bytes (corrupt or truncated)");

  Checkpoint ck;
  ck.source_ = source;
  Reader r(bytes, kHeaderBytes, end, source);
  for (uint64_t i = 0; i < count; ++i) {
    std::string where = "entry #" + std::to_string(i);
    const auto name_len = r.read<uint32_t>(where, "name length");
    if (name_len == 0 || name_len > kMaxName)
      r.fail(where, "name length " + std::to_string(name_len) + " is outside 1..1024");
    const std::string name(r.bytes(name_len, where, "name"));
    if (!printable_name(name)) r.fail(where, "name '" + quoted(name) + "' is not printable ASCII");
    where = "entry '" + name + "'";
    const auto type = r.read<uint8_t>(where, "type");
    const auto ndim = r.read<uint8_t>(where, "dimension count");
    const auto pad = r.read<uint16_t>(where, "padding");
    if (!valid_type(type)) r.fail(where, "unknown type code " + std::to_string(type));
    if (ndim > kMaxDims) r.fail(where, std::to_string(ndim) + " dimensions (at most 8)");
    if (pad != 0) r.fail(where, "padding field is " + std::to_string(pad) + ", expected 0");
    Entry e;
    e.type = Type(type);
    uint64_t elements = 1;
    for (unsigned d = 0; d < ndim; ++d) {
      const auto dim = r.read<uint64_t>(where, "dimension");
      e.shape.push_back(dim);
      if (dim != 0 && elements > UINT64_MAX / dim) r.fail(where, "shape " + shape_string(e.shape) + " overflows");
      elements *= dim;
    }
    if (e.type == Type::text && ndim != 1) r.fail(where, "text entry must have one dimension");
    const auto payload = r.read<uint64_t>(where, "payload length");
    const size_t es = elem_size(e.type);
    if (elements > UINT64_MAX / es || elements * es != payload)
      r.fail(where, "payload length " + std::to_string(payload) + " does not match shape " +
                        shape_string(e.shape) + " of " + type_name(e.type));
    if (payload > r.left())
      r.fail(where, "payload of " + std::to_string(payload) + " bytes exceeds the " + std::to_string(r.left()) +
                        " bytes left (file truncated or corrupt)");
    e.bytes = std::string(r.bytes(size_t(payload), where, "payload"));
    if (ck.entries_.count(name)) r.fail(where, "appears twice");
    ck.entries_.emplace(name, std::move(e));
  }
  if (r.left() != 0)
    header_fail(std::to_string(r.left()) + " unexpected bytes after the last entry (corrupt or truncated)");
  if (sha256_raw(bytes.substr(0, end)) != bytes.substr(end))
    header_fail("checksum mismatch: checkpoint is corrupt or truncated");
  return ck;
}

void Checkpoint::save(const std::string& path) const { write_file_atomic(path, serialize()); }

Checkpoint Checkpoint::load(const std::string& path) { return parse(read_file(path), path); }

// ---------------------------------------------------------------- helpers

namespace {
std::string join_activations(const MlpSpec& s) {
  std::string t;
  for (int l = 0; l < s.layers(); ++l) {
    if (l) t += ',';
    t += activation_name(s.activation(l));
  }
  return t;
}
std::string where_of(const Checkpoint& ck) { return ck.source().empty() ? "checkpoint" : ck.source(); }
[[noreturn]] void entry_error(const Checkpoint& ck, const std::string& name, const std::string& what) {
  throw InputError(where_of(ck) + ": entry '" + name + "': " + what);
}
std::string list(const std::vector<int64_t>& v) {
  if (v.size() > 70) return "[" + std::to_string(v.size()) + " widths]";
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) s += ',';
    s += std::to_string(v[i]);
  }
  s += ']';
  return s;
}
}  // namespace

void save_mlp(Checkpoint& ck, const std::string& prefix, const Mlp& net) {
  std::vector<int64_t> sizes;
  for (int w : net.spec().sizes()) sizes.push_back(w);
  ck.put_i64(prefix + "/sizes", sizes);
  ck.put_text(prefix + "/activations", join_activations(net.spec()));
  ck.put_f32(prefix + "/params", std::span<const float>(net.params().data(), size_t(net.num_params())));
}

MlpSpec load_mlp_spec(const Checkpoint& ck, const std::string& prefix) {
  const std::string sn = prefix + "/sizes", an = prefix + "/activations", pn = prefix + "/params";
  const auto sizes = ck.i64(sn);
  if (sizes.size() < 2 || size_t(sizes.size()) > size_t(kMaxMlpLayers) + 1)
    entry_error(ck, sn, "needs 2.." + std::to_string(kMaxMlpLayers + 1) + " widths, has " +
                            std::to_string(sizes.size()));
  for (int64_t w : sizes)
    if (w <= 0 || w > kMaxMlpWidth)
      entry_error(ck, sn, "width " + std::to_string(w) + " outside 1.." + std::to_string(kMaxMlpWidth));
  // Widths <= 2^16 and <= 64 layers: every term and the sum fit in 64 bits.
  uint64_t count = 0;
  for (size_t l = 0; l + 1 < sizes.size(); ++l)
    count += uint64_t(sizes[l]) * uint64_t(sizes[l + 1]) + uint64_t(sizes[l + 1]);
  if (count > kMaxMlpParams)
    entry_error(ck, sn, "network sizes " + list(sizes) + " need " + std::to_string(count) +
                            " parameters (at most " + std::to_string(kMaxMlpParams) + ")");
  // The parameters must already be in the file: nothing is allocated for a
  // network whose stored parameters could not fill it.
  if (ck.type(pn) != Checkpoint::Type::f32)
    entry_error(ck, pn, std::string("has type ") + Checkpoint::type_name(ck.type(pn)) + ", expected float32");
  const Checkpoint::Shape ps = ck.shape(pn);
  if (ps != Checkpoint::Shape{count})
    entry_error(ck, pn, "has shape " + shape_string(ps) + ", but network sizes " + list(sizes) + " need [" +
                            std::to_string(count) + "]");
  const std::string text = ck.text(an);
  if (text.size() > 64 * (size_t(kMaxMlpLayers) + 1))
    entry_error(ck, an, "is " + std::to_string(text.size()) + " characters long (corrupt)");
  std::vector<Activation> acts;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::string tok = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    acts.push_back(parse_activation(tok, where_of(ck) + ": entry '" + an + "'"));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (acts.size() != sizes.size() - 1)
    entry_error(ck, an, "has " + std::to_string(acts.size()) + " activations, expected " +
                            std::to_string(sizes.size() - 1));
  MlpSpec s;
  s.inputs = int(sizes.front());
  s.outputs = int(sizes.back());
  for (size_t i = 1; i + 1 < sizes.size(); ++i) s.hidden.push_back(int(sizes[i]));
  s.hidden_activations.assign(acts.begin(), acts.end() - 1);
  s.output_activation = acts.back();
  return s;
}

void load_mlp(const Checkpoint& ck, const std::string& prefix, Mlp& net) {
  const std::string sn = prefix + "/sizes";
  std::vector<int64_t> want;
  for (int w : net.spec().sizes()) want.push_back(w);
  const auto got = ck.i64(sn);
  if (got != want) entry_error(ck, sn, "network sizes " + list(got) + " differ from this network's " + list(want));
  const std::string an = prefix + "/activations";
  const std::string acts = ck.text(an);
  if (acts != join_activations(net.spec()))
    entry_error(ck, an, "activations '" + acts.substr(0, 200) + "' differ from this network's '" +
                            join_activations(net.spec()) + "'");
  const std::string pn = prefix + "/params";
  // Into a copy first: a rejected file leaves the network as it was.
  Eigen::VectorXf p(net.num_params());
  ck.read_f32(pn, std::span<float>(p.data(), size_t(p.size())), {uint64_t(net.num_params())});
  for (Eigen::Index i = 0; i < p.size(); ++i)
    if (!std::isfinite(p[i]))
      entry_error(ck, pn, "parameter " + std::to_string(i) + " is " + std::to_string(p[i]) +
                              " (every weight must be finite)");
  net.params() = p;
}

Mlp make_mlp(const Checkpoint& ck, const std::string& prefix) {
  Mlp net(load_mlp_spec(ck, prefix));
  load_mlp(ck, prefix, net);
  return net;
}

void save_normalizer(Checkpoint& ck, const std::string& prefix, const RunningNormalizer& n) {
  const double count = n.count();
  ck.put_f64(prefix + "/count", std::span<const double>(&count, 1));
  ck.put_f64(prefix + "/mean", std::span<const double>(n.mean().data(), size_t(n.dim())));
  ck.put_f64(prefix + "/var", std::span<const double>(n.var().data(), size_t(n.dim())));
  const double config[2] = {n.clip(), n.eps()};
  ck.put_f64(prefix + "/config", config);
}

void load_normalizer(const Checkpoint& ck, const std::string& prefix, RunningNormalizer& n) {
  double count = 0;
  ck.read_f64(prefix + "/count", std::span<double>(&count, 1), {1});
  Eigen::VectorXd mean(n.dim()), var(n.dim());
  ck.read_f64(prefix + "/mean", std::span<double>(mean.data(), size_t(n.dim())), {uint64_t(n.dim())});
  ck.read_f64(prefix + "/var", std::span<double>(var.data(), size_t(n.dim())), {uint64_t(n.dim())});
  if (!(count >= 0) || !std::isfinite(count)) entry_error(ck, prefix + "/count", "must be finite and >= 0");
  if (!mean.allFinite()) entry_error(ck, prefix + "/mean", "contains a non-finite value");
  if (!var.allFinite() || !(var.array() >= 0).all()) entry_error(ck, prefix + "/var", "must be finite and >= 0");
  n.set_state(count, mean, var);
}

RunningNormalizer make_normalizer(const Checkpoint& ck, const std::string& prefix, int dim) {
  double config[2] = {0, 0};
  ck.read_f64(prefix + "/config", std::span<double>(config, 2), {2});
  if (!(config[0] > 0) || !std::isfinite(config[0])) entry_error(ck, prefix + "/config", "clip must be > 0");
  if (!(config[1] >= 0) || !std::isfinite(config[1])) entry_error(ck, prefix + "/config", "eps must be >= 0");
  RunningNormalizer n(dim, config[0], config[1]);
  load_normalizer(ck, prefix, n);
  return n;
}

void save_adam(Checkpoint& ck, const std::string& prefix, const Adam& opt) {
  ck.put_f32(prefix + "/m", std::span<const float>(opt.m().data(), size_t(opt.size())));
  ck.put_f32(prefix + "/v", std::span<const float>(opt.v().data(), size_t(opt.size())));
  const int64_t step = opt.steps();
  ck.put_i64(prefix + "/step", std::span<const int64_t>(&step, 1));
  const AdamConfig& c = opt.config();
  const double config[5] = {c.lr, c.beta1, c.beta2, c.eps, c.weight_decay};
  ck.put_f64(prefix + "/config", config);
}

void load_adam(const Checkpoint& ck, const std::string& prefix, Adam& opt, bool restore_config) {
  const auto n = uint64_t(opt.size());
  Eigen::VectorXf m(opt.size()), v(opt.size());
  ck.read_f32(prefix + "/m", std::span<float>(m.data(), n), {n});
  ck.read_f32(prefix + "/v", std::span<float>(v.data(), n), {n});
  const auto step = ck.i64(prefix + "/step");
  if (step.size() != 1 || step[0] < 0) entry_error(ck, prefix + "/step", "expected one count >= 0");
  if (!(v.array() >= 0).all()) entry_error(ck, prefix + "/v", "second moments must be >= 0");
  if (restore_config) {
    double c[5];
    ck.read_f64(prefix + "/config", c, {5});
    opt.config() = AdamConfig{c[0], c[1], c[2], c[3], c[4]};
  }
  opt.set_state(m, v, step[0]);
}

void save_rng(Checkpoint& ck, const std::string& name, const Rng& rng) {
  const Rng::State s = rng.state();
  ck.put_u64(name, s);
}

void load_rng(const Checkpoint& ck, const std::string& name, Rng& rng) {
  const auto words = ck.u64(name);
  if (words.size() != 4) entry_error(ck, name, "expected 4 state words, has " + std::to_string(words.size()));
  if (words[0] == 0 && words[1] == 0 && words[2] == 0 && words[3] == 0)
    entry_error(ck, name, "an all-zero state is not a valid generator state");
  rng.set_state({words[0], words[1], words[2], words[3]});
}

}  // namespace s2c::nn
