#include "backend/sim/robots/registry.h"

#include <functional>
#include <utility>

#include "backend/base/error.h"
#include "backend/sim/robots/go2walk/go2walk.h"

namespace s2c::sim {
namespace {
using Factory = std::function<std::unique_ptr<RobotModel>(const RobotsConfig&)>;
const std::vector<std::pair<std::string, Factory>>& table() {
  static const std::vector<std::pair<std::string, Factory>> t = {
      {"go2", [](const RobotsConfig& c) { return make_go2_model(c.go2); }},
      {"go2walk", [](const RobotsConfig& c) { return make_go2walk_model(c.go2, c.go2walk); }},
      {"planar", [](const RobotsConfig& c) { return make_planar_model(c.planar); }},
      {"human", [](const RobotsConfig& c) { return make_human_model(c.human); }},
  };
  return t;
}
}  // namespace

const std::vector<std::string>& robot_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (auto& [k, f] : table()) n.push_back(k);
    return n;
  }();
  return names;
}

std::unique_ptr<RobotModel> make_robot_model(const std::string& name, const RobotsConfig& cfg) {
  for (auto& [k, f] : table())
    if (k == name) return f(cfg);
  std::string known;
  for (auto& n : robot_names()) known += (known.empty() ? "" : " | ") + n;
  throw InputError("robot '" + name + "' is unknown (expected " + known + ")");
}

}  // namespace s2c::sim
