#include "backend/base/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "backend/base/error.h"
#include "backend/base/hash.h"
#include "backend/base/text.h"

namespace s2c::config {
namespace {

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

std::string fmt(double x) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  std::string s(buf, r.ptr);
  // YAML would read "1e+20" fine, but keep integers looking like numbers with a point
  // only when needed: 5 -> "5", 0.25 -> "0.25".
  return s;
}

std::string range_text(double lo, double hi) { return "[" + fmt(lo) + ", " + fmt(hi) + "]"; }

// ---------------------------------------------------------------- Loader
class Loader final : public Visitor {
 public:
  Loader(YAML::Node root, std::string where) : where_(std::move(where)) {
    if (root && !root.IsNull() && !root.IsMap())
      throw InputError(where_ + ": the document must be a mapping of keys to values");
    stack_.push_back({root, "", {}});
  }

  void finish() { check_unknown(stack_.back()); }

  void value(const char* key, double& v, double lo, double hi, const char*) override {
    if (auto n = get(key)) v = real(n, key, lo, hi);
  }
  void value(const char* key, int& v, int lo, int hi, const char*) override {
    if (auto n = get(key)) v = static_cast<int>(integer(n, key, lo, hi));
  }
  void value(const char* key, int64_t& v, int64_t lo, int64_t hi, const char*) override {
    if (auto n = get(key)) v = integer(n, key, lo, hi);
  }
  void value(const char* key, bool& v, const char*) override {
    if (auto n = get(key)) v = boolean(n, key);
  }
  void value(const char* key, std::string& v, const std::vector<std::string>& choices,
             const char*) override {
    if (auto n = get(key)) v = text(n, key, choices);
  }
  void value(const char* key, std::vector<int>& v, int lo, int hi, const char*) override {
    if (auto n = get(key)) {
      v.clear();
      for (const auto& e : seq(n, key)) v.push_back(static_cast<int>(integer(e, key, lo, hi)));
    }
  }
  void value(const char* key, std::vector<double>& v, double lo, double hi, const char*) override {
    if (auto n = get(key)) {
      v.clear();
      for (const auto& e : seq(n, key)) v.push_back(real(e, key, lo, hi));
    }
  }
  void value(const char* key, std::vector<std::string>& v, const std::vector<std::string>& choices,
             const char*) override {
    if (auto n = get(key)) {
      v.clear();
      for (const auto& e : seq(n, key)) v.push_back(text(e, key, choices));
    }
  }
  void begin(const char* key, const char*) override {
    YAML::Node n = get(key);
    if (n && !n.IsNull() && !n.IsMap())
      throw InputError(at(n) + ": " + path(key) + " must be a mapping (a section of keys)");
    stack_.push_back({n, path(key), {}});
  }
  void end() override {
    check_unknown(stack_.back());
    stack_.pop_back();
  }

 private:
  struct Frame {
    YAML::Node node;
    std::string path;
    std::vector<std::string> seen;
  };

  std::string path(const char* key) const {
    const auto& p = stack_.back().path;
    return p.empty() ? std::string(key) : p + "." + key;
  }
  std::string at(const YAML::Node& n) const {
    auto m = n.Mark();
    return m.line >= 0 ? where_ + ":" + std::to_string(m.line + 1) : where_;
  }
  YAML::Node get(const char* key) {
    Frame& f = stack_.back();
    f.seen.emplace_back(key);
    if (!f.node || !f.node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& cn = f.node;
    YAML::Node n = cn[key];
    if (!n.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    return n;
  }
  void check_unknown(const Frame& f) const {
    if (!f.node || !f.node.IsMap()) return;
    for (const auto& kv : f.node) {
      const std::string k = kv.first.as<std::string>();
      if (std::find(f.seen.begin(), f.seen.end(), k) == f.seen.end()) {
        std::string full = f.path.empty() ? k : f.path + "." + k;
        throw InputError(at(kv.first) + ": key '" + printable(full) + "' is unknown (expected one of: " +
                         join(f.seen) + ")");
      }
    }
  }
  std::string scalar(const YAML::Node& n, const char* key, const char* expected) const {
    if (!n.IsScalar()) throw InputError(at(n) + ": " + path(key) + ": expected " + expected);
    return n.Scalar();
  }
  double real(const YAML::Node& n, const char* key, double lo, double hi) const {
    std::string s = scalar(n, key, "a number");
    double x = 0;
    auto r = std::from_chars(s.data(), s.data() + s.size(), x);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(x))
      throw InputError(bad_value(at(n), path(key), s, "expected a number in " + range_text(lo, hi)));
    if (x < lo || x > hi)
      throw InputError(bad_value(at(n), path(key), s, "out of range " + range_text(lo, hi)));
    return x;
  }
  int64_t integer(const YAML::Node& n, const char* key, int64_t lo, int64_t hi) const {
    std::string s = scalar(n, key, "an integer");
    int64_t v = 0;
    auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size()) {
      // Accept integral values written in floating-point form, such as 1e6.
      double x = 0;
      auto rd = std::from_chars(s.data(), s.data() + s.size(), x);
      if (rd.ec != std::errc() || rd.ptr != s.data() + s.size() || !std::isfinite(x) ||
          x != std::floor(x) || std::fabs(x) > 9e18)
        throw InputError(bad_value(at(n), path(key), s,
                                   "expected an integer in " + range_text(double(lo), double(hi))));
      v = static_cast<int64_t>(x);
    }
    if (v < lo || v > hi)
      throw InputError(
          bad_value(at(n), path(key), s, "out of range " + range_text(double(lo), double(hi))));
    return v;
  }
  bool boolean(const YAML::Node& n, const char* key) const {
    std::string s = scalar(n, key, "true or false");
    if (s == "true" || s == "True" || s == "yes" || s == "on" || s == "1") return true;
    if (s == "false" || s == "False" || s == "no" || s == "off" || s == "0") return false;
    throw InputError(bad_value(at(n), path(key), s, "expected true or false"));
  }
  std::string text(const YAML::Node& n, const char* key,
                   const std::vector<std::string>& choices) const {
    std::string s = scalar(n, key, "a string");
    // NUL, control characters and bad UTF-8 cannot be written back by to_yaml
    // (and have no business in a name or a path).
    const bool controls = std::any_of(s.begin(), s.end(), [](char c) {
      return (static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f;
    });
    if (controls || !valid_text(s))
      throw InputError(bad_value(at(n), path(key), printable(s),
                                 "expected text without control characters, NUL bytes or invalid UTF-8"));
    if (!choices.empty() && std::find(choices.begin(), choices.end(), s) == choices.end())
      throw InputError(bad_value(at(n), path(key), s, "expected one of: " + join(choices, " | ")));
    return s;
  }
  std::vector<YAML::Node> seq(const YAML::Node& n, const char* key) const {
    if (!n.IsSequence()) throw InputError(at(n) + ": " + path(key) + ": expected a list [a, b, ...]");
    std::vector<YAML::Node> out;
    for (const auto& e : n) out.push_back(e);
    return out;
  }

  std::string where_;
  std::vector<Frame> stack_;
};

// Before any key is read: every mapping key is a scalar and appears once
// (yaml-cpp would keep the first of two equal keys silently), and nesting
// stays shallow. `path` is the dotted key path of `n`.
constexpr int kMaxDepth = 32;

const char* kind_of(const YAML::Node& n) {
  if (n.IsMap()) return "mapping";
  if (n.IsSequence()) return "list";
  if (n.IsNull()) return "null";
  return "scalar";
}

void check_tree(const YAML::Node& n, const std::string& path, const std::string& where, int depth) {
  auto at = [&](const YAML::Node& x) {
    auto m = x.Mark();
    return m.line >= 0 ? where + ":" + std::to_string(m.line + 1) : where;
  };
  if (depth > kMaxDepth)
    throw InputError(at(n) + ": " + (path.empty() ? std::string("document") : path) + ": nested more than " +
                     std::to_string(kMaxDepth) + " levels deep");
  if (n.IsMap()) {
    std::vector<std::string> seen;
    for (const auto& kv : n) {
      if (!kv.first.IsScalar())
        throw InputError(at(kv.first) + ": " + (path.empty() ? std::string("top-level mapping") : path) +
                         ": a key must be a plain name, found a " + kind_of(kv.first));
      const std::string k = kv.first.Scalar();
      const std::string full = path.empty() ? k : path + "." + k;
      if (std::find(seen.begin(), seen.end(), k) != seen.end())
        throw InputError(at(kv.first) + ": key '" + printable(full) + "' appears twice");
      seen.push_back(k);
      check_tree(kv.second, full, where, depth + 1);
    }
  } else if (n.IsSequence()) {
    for (const auto& e : n) check_tree(e, path, where, depth + 1);
  }
}

// ---------------------------------------------------------------- Writer
class Writer final : public Visitor {
 public:
  std::ostringstream out;

  void value(const char* key, double& v, double lo, double hi, const char* help) override {
    line(key, fmt(v), std::string(help) + " " + range_text(lo, hi));
  }
  void value(const char* key, int& v, int lo, int hi, const char* help) override {
    line(key, std::to_string(v), std::string(help) + " " + range_text(lo, hi));
  }
  void value(const char* key, int64_t& v, int64_t lo, int64_t hi, const char* help) override {
    line(key, std::to_string(v), std::string(help) + " " + range_text(double(lo), double(hi)));
  }
  void value(const char* key, bool& v, const char* help) override {
    line(key, v ? "true" : "false", help);
  }
  void value(const char* key, std::string& v, const std::vector<std::string>& choices,
             const char* help) override {
    std::string h = help;
    if (!choices.empty()) h += " (" + join(choices, " | ") + ")";
    line(key, quote(v), h);
  }
  void value(const char* key, std::vector<int>& v, int, int, const char* help) override {
    std::vector<std::string> s;
    for (int x : v) s.push_back(std::to_string(x));
    line(key, "[" + join(s) + "]", help);
  }
  void value(const char* key, std::vector<double>& v, double, double, const char* help) override {
    std::vector<std::string> s;
    for (double x : v) s.push_back(fmt(x));
    line(key, "[" + join(s) + "]", help);
  }
  void value(const char* key, std::vector<std::string>& v, const std::vector<std::string>& choices,
             const char* help) override {
    std::vector<std::string> s;
    for (auto& x : v) s.push_back(quote(x));
    std::string h = help;
    if (!choices.empty()) h += " (" + join(choices, " | ") + ")";
    line(key, "[" + join(s) + "]", h);
  }
  void begin(const char* key, const char* help) override {
    if (help && *help) out << indent() << "# " << help << "\n";
    out << indent() << key << ":\n";
    ++depth_;
  }
  void end() override { --depth_; }

 private:
  static std::string quote(const std::string& s) {
    bool plain = !s.empty() && s.find_first_of(":#{}[],&*!|>'\"%@`") == std::string::npos &&
                 s.front() != ' ' && s.back() != ' ' && s != "true" && s != "false" &&
                 s != "null" && s != "yes" && s != "no" && s != "on" && s != "off";
    if (plain) {
      double d;
      auto r = std::from_chars(s.data(), s.data() + s.size(), d);
      if (r.ec == std::errc() && r.ptr == s.data() + s.size()) plain = false;
    }
    if (plain) return s;
    std::string q = "\"";
    for (char c : s) {
      if (c == '"' || c == '\\') q += '\\';
      q += c;
    }
    return q + "\"";
  }
  std::string indent() const { return std::string(2 * depth_, ' '); }
  void line(const char* key, const std::string& v, const std::string& help) {
    std::string l = indent() + key + ": " + v;
    if (!help.empty()) {
      if (l.size() < 40) l.resize(40, ' ');
      l += "  # " + help;
    }
    out << l << "\n";
  }
  int depth_ = 0;
};

// ---------------------------------------------------------------- Keys
class KeyLister final : public Visitor {
 public:
  std::vector<std::string> keys;
  void value(const char* k, double&, double, double, const char*) override { add(k); }
  void value(const char* k, int&, int, int, const char*) override { add(k); }
  void value(const char* k, int64_t&, int64_t, int64_t, const char*) override { add(k); }
  void value(const char* k, bool&, const char*) override { add(k); }
  void value(const char* k, std::string&, const std::vector<std::string>&, const char*) override {
    add(k);
  }
  void value(const char* k, std::vector<int>&, int, int, const char*) override { add(k); }
  void value(const char* k, std::vector<double>&, double, double, const char*) override { add(k); }
  void value(const char* k, std::vector<std::string>&, const std::vector<std::string>&,
             const char*) override {
    add(k);
  }
  void begin(const char* k, const char*) override { prefix_.push_back(k); }
  void end() override { prefix_.pop_back(); }

 private:
  void add(const char* k) {
    std::string p;
    for (auto& s : prefix_) p += s + ".";
    keys.push_back(p + k);
  }
  std::vector<std::string> prefix_;
};

}  // namespace

namespace detail {

void load_yaml_text(const std::string& text, const std::string& where, Root& root) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::string msg = e.msg;
    throw InputError(where + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + msg);
  }
  if (!doc.IsDefined() || doc.IsNull())
    throw InputError(where + ": the file is empty (no keys; write {} to mean all defaults)");
  check_tree(doc, "", where, 0);
  Loader l(doc, where);
  root.visit(l);
  l.finish();
}

void apply_overrides(const std::vector<std::string>& assignments, Root& root) {
  for (const auto& a : assignments) {
    auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("--set: '" + a + "' is not of the form key.path=value");
    std::string key = a.substr(0, eq), val = a.substr(eq + 1);
    // Build {k1: {k2: {k3: value}}} and load it like a file.
    std::vector<std::string> parts;
    size_t s = 0;
    while (true) {
      auto d = key.find('.', s);
      parts.push_back(key.substr(s, d - s));
      if (d == std::string::npos) break;
      s = d + 1;
    }
    YAML::Node leaf;
    try {
      leaf = YAML::Load(val);
    } catch (const YAML::Exception&) {
      leaf = YAML::Node(val);
    }
    if (!leaf.IsDefined() || leaf.IsNull()) leaf = YAML::Node(val);
    YAML::Node cur = leaf;
    for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
      if (it->empty()) throw InputError("--set: '" + a + "' has an empty key segment");
      YAML::Node m(YAML::NodeType::Map);
      m[*it] = cur;
      cur = m;
    }
    check_tree(cur, "", "--set " + key, 0);
    Loader l(cur, "--set " + key);
    root.visit(l);
    l.finish();
  }
}

std::string to_yaml(Root& root, const std::string& title) {
  Writer w;
  if (!title.empty()) w.out << "# " << title << "\n";
  root.visit(w);
  return w.out.str();
}

std::vector<std::string> keys(Root& root) {
  KeyLister k;
  root.visit(k);
  return k.keys;
}

}  // namespace detail

std::string hash_text(const std::string& canonical) { return sha256_hex(canonical); }

std::string read_file_or_throw(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path + ": is a directory, expected a YAML file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open file (does it exist?)");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace s2c::config
