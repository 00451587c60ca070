// Typed configuration structs, YAML files and command-line overrides.
//
// Every configurable struct lists its keys once, in a `visit` member:
//
//   struct FieldRules {
//     double length = 5.2;
//     void visit(config::Visitor& v) {
//       v.value("length", length, 1.0, 100.0, "field length along x (m)");
//     }
//   };
//
// That single list drives loading (unknown keys and out-of-range values are
// InputErrors naming file, key and value), overrides (`key.path=value`),
// writing a commented example file, and the content hash used for caching.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace s2c::config {

class Visitor {
 public:
  virtual ~Visitor() = default;
  virtual void value(const char* key, double& v, double lo, double hi, const char* help) = 0;
  virtual void value(const char* key, int& v, int lo, int hi, const char* help) = 0;
  virtual void value(const char* key, int64_t& v, int64_t lo, int64_t hi, const char* help) = 0;
  virtual void value(const char* key, bool& v, const char* help) = 0;
  // `choices` empty: any string.
  virtual void value(const char* key, std::string& v, const std::vector<std::string>& choices,
                     const char* help) = 0;
  virtual void value(const char* key, std::vector<int>& v, int lo, int hi, const char* help) = 0;
  virtual void value(const char* key, std::vector<double>& v, double lo, double hi,
                     const char* help) = 0;
  virtual void value(const char* key, std::vector<std::string>& v,
                     const std::vector<std::string>& choices, const char* help) = 0;
  virtual void begin(const char* key, const char* help) = 0;
  virtual void end() = 0;
};

template <class T>
void section(Visitor& v, const char* key, T& t, const char* help) {
  v.begin(key, help);
  t.visit(v);
  v.end();
}


namespace detail {
struct Root {
  virtual ~Root() = default;
  virtual void visit(Visitor& v) = 0;
};
template <class T>
struct RootOf final : Root {
  explicit RootOf(T& t) : t(t) {}
  void visit(Visitor& v) override { t.visit(v); }
  T& t;
};
void load_yaml_text(const std::string& text, const std::string& where, Root& root);
void apply_overrides(const std::vector<std::string>& assignments, Root& root);
std::string to_yaml(Root& root, const std::string& title);
std::vector<std::string> keys(Root& root);
}  // namespace detail

// Loads `path` into `cfg`. Missing file, a directory, an empty document, YAML
// syntax errors, unknown or duplicate keys, non-scalar keys, nesting deeper
// than 32 levels and bad values (a list or mapping where a scalar belongs,
// text with NUL or control characters) are InputErrors naming the file, line
// and key.
template <class T>
void load_file(const std::string& path, T& cfg);

// Applies "a.b.c=value" assignments (value in YAML syntax: 3, true, [1, 2]).
template <class T>
void apply_overrides(const std::vector<std::string>& assignments, T& cfg) {
  detail::RootOf<T> r(cfg);
  detail::apply_overrides(assignments, r);
}

template <class T>
void load_text(const std::string& text, const std::string& where, T& cfg) {
  detail::RootOf<T> r(cfg);
  detail::load_yaml_text(text, where, r);
}

// The whole config as commented YAML: loading it back gives the same struct.
template <class T>
std::string to_yaml(T& cfg, const std::string& title = "") {
  detail::RootOf<T> r(cfg);
  return detail::to_yaml(r, title);
}

// SHA-256 (hex) of the canonical YAML form: equal configs, equal hashes.
std::string hash_text(const std::string& canonical);
template <class T>
std::string hash(T& cfg) {
  detail::RootOf<T> r(cfg);
  return hash_text(detail::to_yaml(r, ""));
}

// Every dotted key path, in order (for `--help` texts and tests).
template <class T>
std::vector<std::string> keys(T& cfg) {
  detail::RootOf<T> r(cfg);
  return detail::keys(r);
}

std::string read_file_or_throw(const std::string& path);

template <class T>
void load_file(const std::string& path, T& cfg) {
  load_text(read_file_or_throw(path), path, cfg);
}

}  // namespace s2c::config
