#include "backend/sim/robots/registry.h"

#include <algorithm>
#include <utility>

#include "backend/base/error.h"
#include "backend/sim/robots/go2walk/go2walk.h"

namespace s2c::sim {
namespace {
struct Entry {
  std::string name;
  RobotFactory make;
  bool scripted_only = false;
};
struct Registry {
  std::vector<Entry> entries;
  std::vector<std::string> names;
};
Registry& registry() {
  static Registry r = [] {
    Registry t;
    auto add = [&](const char* n, RobotFactory f, bool scripted_only = false) {
      t.entries.push_back({n, std::move(f), scripted_only});
      t.names.push_back(n);
    };
    // One line per robot.
    add("go2", [](const RobotsConfig& c) { return make_go2_model(c.go2); });
    add("go2walk", [](const RobotsConfig& c) { return make_go2walk_model(c.go2, c.go2walk); });
    add("planar", [](const RobotsConfig& c) { return make_planar_model(c.planar); });
    add("human", [](const RobotsConfig& c) { return make_human_model(c.human); }, true);
    return t;
  }();
  return r;
}
}  // namespace

const std::vector<std::string>& robot_names() { return registry().names; }

std::vector<std::string> policy_robot_names() {
  std::vector<std::string> v;
  for (const auto& e : registry().entries)
    if (!e.scripted_only) v.push_back(e.name);
  return v;
}

void register_robot(const std::string& name, RobotFactory make, bool scripted_only) {
  const bool plain = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
  if (!plain) throw_input("robot registry", "name", name, "a plain name of a-z, 0-9 and _");
  for (const auto& e : registry().entries)
    if (e.name == name) throw_input("robot registry", "name", name, "a name not registered yet");
  if (!make) throw_input("robot registry", "make", name, "a factory");
  registry().entries.push_back({name, std::move(make), scripted_only});
  registry().names.push_back(name);
}

std::unique_ptr<RobotModel> make_robot_model(const std::string& name, const RobotsConfig& cfg) {
  for (const auto& e : registry().entries)
    if (e.name == name) return e.make(cfg);
  std::string known;
  for (auto& n : robot_names()) known += (known.empty() ? "" : " | ") + n;
  throw InputError("robot '" + name + "' is unknown (expected " + known + ")");
}

}  // namespace s2c::sim
