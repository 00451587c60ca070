#include "backend/policy/manifest.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>
#include <type_traits>

#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/text.h"

namespace s2c::policy {

namespace fs = std::filesystem;
using nlohmann::json;

bool valid_method_name(const std::string& n) {
  if (n.empty() || n.size() > 64) return false;
  return std::all_of(n.begin(), n.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ||
           c == '+';
  });
}

namespace {

std::string manifest_path(const std::string& dir) { return (fs::path(dir) / "manifest.json").string(); }

// A relative path that stays inside the deploy folder.
bool inside(const std::string& rel) {
  if (rel.empty()) return false;
  fs::path p(rel);
  if (p.is_absolute()) return false;
  for (const auto& part : p.lexically_normal())
    if (part == "..") return false;
  return true;
}

// Hostile text in one line: escaped and cut (base/text.h).
std::string shown(const std::string& s) { return printable(s, 60); }
// A bounded, escaped excerpt of a JSON value for an error message. The
// parser already bounded the depth, so dump() cannot recurse deeply; invalid
// UTF-8 is replaced instead of thrown.
std::string excerpt(const json& j) {
  return printable(j.dump(-1, ' ', false, json::error_handler_t::replace), 60);
}

void validate(const DeployManifest& m, const std::string& where) {
  if (m.format != kDeployFormat)
    throw_input(where, "format", shown(m.format), std::string("expected '") + kDeployFormat + "'");
  if (m.methods.empty()) throw_input(where, "methods", "[]", "expected at least one method");
  if (m.methods.size() > kMaxManifestMethods)
    throw_input(where, "methods", std::to_string(m.methods.size()) + " entries",
                "expected at most " + std::to_string(kMaxManifestMethods));
  std::set<std::string> seen;
  for (size_t i = 0; i < m.methods.size(); ++i) {
    const auto& e = m.methods[i];
    std::string f = "methods[" + std::to_string(i) + "]";
    if (!valid_method_name(e.name))
      throw_input(where, f + ".name", shown(e.name), "expected 1..64 characters of [A-Za-z0-9_.+-]");
    if (!seen.insert(e.name).second) throw_input(where, f + ".name", shown(e.name), "duplicate method name");
    if (!inside(e.file) || e.file.size() > 4096 || !valid_text(e.file))
      throw_input(where, f + ".file", shown(e.file),
                  "expected a path relative to the deploy folder, inside it");
  }
}

template <class T>
T get(const json& j, const char* key, const std::string& where, const std::string& field) {
  if (!j.contains(key)) throw_input(where, field, "", "missing");
  const json& v = j.at(key);
  if constexpr (std::is_same_v<T, std::string>) {
    if (!v.is_string()) throw_input(where, field, excerpt(v), "expected a string");
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) throw_input(where, field, excerpt(v), "expected true or false");
  }
  return v.get<T>();
}

void only_keys(const json& j, std::initializer_list<const char*> keys, const std::string& where,
               const std::string& prefix) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) throw_input(where, prefix + shown(it.key()), excerpt(it.value()), "unknown key");
  }
}

// Thrown by the parser callback to stop at the first too-deep value.
struct TooDeep {
  int depth;
};

}  // namespace

DeployManifest read_manifest(const std::string& dir) {
  const std::string where = manifest_path(dir);
  std::error_code ec;
  if (fs::is_directory(where, ec)) throw InputError(where + ": is a directory, expected a JSON file");
  const auto bytes = fs::file_size(where, ec);
  if (!ec && bytes > kMaxManifestBytes)
    throw InputError(where + ": " + std::to_string(bytes) + " bytes (a manifest is at most " +
                     std::to_string(kMaxManifestBytes) + ")");
  std::string text = read_file(where);
  if (text.size() > kMaxManifestBytes)
    throw InputError(where + ": more than " + std::to_string(kMaxManifestBytes) + " bytes");
  json j;
  try {
    // Depth is bounded while parsing: a hostile file nested a million levels
    // deep is refused at level kMaxManifestDepth + 1, before any value of it
    // is printed or destroyed recursively.
    j = json::parse(text, [](int depth, json::parse_event_t ev, json&) {
      if ((ev == json::parse_event_t::object_start || ev == json::parse_event_t::array_start) &&
          depth >= kMaxManifestDepth)
        throw TooDeep{depth + 1};
      return true;
    });
  } catch (const TooDeep& d) {
    throw InputError(where + ": nested more than " + std::to_string(kMaxManifestDepth) +
                     " levels deep (a manifest needs 3)");
  } catch (const json::exception& e) {
    throw InputError(where + ": not JSON (" + printable(e.what(), 160) + ")");
  }
  if (!j.is_object()) throw_input(where, "(top level)", excerpt(j), "expected an object");
  only_keys(j, {"format", "robot", "opponent", "variant", "methods"}, where, "");
  DeployManifest m;
  m.format = get<std::string>(j, "format", where, "format");
  m.robot = get<std::string>(j, "robot", where, "robot");
  m.opponent = j.contains("opponent") ? get<std::string>(j, "opponent", where, "opponent") : "";
  m.variant = get<std::string>(j, "variant", where, "variant");
  if (!j.contains("methods") || !j["methods"].is_array())
    throw_input(where, "methods", j.contains("methods") ? excerpt(j["methods"]) : "", "expected a list");
  if (j["methods"].size() > kMaxManifestMethods)
    throw_input(where, "methods", std::to_string(j["methods"].size()) + " entries",
                "expected at most " + std::to_string(kMaxManifestMethods));
  for (size_t i = 0; i < j["methods"].size(); ++i) {
    const json& e = j["methods"][i];
    std::string f = "methods[" + std::to_string(i) + "]";
    if (!e.is_object()) throw_input(where, f, excerpt(e), "expected an object");
    only_keys(e, {"name", "file", "filtered"}, where, f + ".");
    ManifestMethod mm;
    mm.name = get<std::string>(e, "name", where, f + ".name");
    mm.file = get<std::string>(e, "file", where, f + ".file");
    mm.filtered = e.contains("filtered") ? get<bool>(e, "filtered", where, f + ".filtered") : false;
    m.methods.push_back(mm);
  }
  validate(m, where);
  return m;
}

void write_manifest(const std::string& dir, const DeployManifest& m) {
  validate(m, manifest_path(dir));
  json j;
  j["format"] = m.format;
  j["robot"] = m.robot;
  j["opponent"] = m.opponent;
  j["variant"] = m.variant;
  j["methods"] = json::array();
  for (const auto& e : m.methods)
    j["methods"].push_back({{"name", e.name}, {"file", e.file}, {"filtered", e.filtered}});
  make_dirs(dir);
  write_file_atomic(manifest_path(dir), j.dump(2) + "\n");
}

}  // namespace s2c::policy
