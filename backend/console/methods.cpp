#include "backend/console/methods.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <set>
#include <type_traits>

#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/base/text.h"
#include "backend/filter/learned.h"
#include "backend/filter/networks.h"
#include "backend/nn/checkpoint.h"
#include "backend/sim/robots/registry.h"
#include "backend/sim/scripted.h"

namespace s2c::console {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
std::string manifest_path(const std::string& dir) { return (fs::path(dir) / "manifest.json").string(); }
// Hostile text in one line: escaped and cut (base/text.h).
std::string shown(const std::string& s) { return printable(s, 60); }
}  // namespace


namespace {
// Without trained methods a joint-level robot (go2) can only stand; the
// others play the scripted strategies (they take velocity commands).
bool joint_level(const std::string& robot) {
  const auto& names = sim::robot_names();
  if (std::find(names.begin(), names.end(), robot) == names.end()) return false;
  return sim::make_robot_model(robot, sim::RobotsConfig{})->joint_level();
}
}  // namespace

MethodSet MethodSet::load(const std::string& dir, const MethodContext& ctx) {
  MethodSet s;
  s.dir_ = dir;
  s.identity_ = std::make_shared<filter::IdentityFilter>(ctx.filter_obs_dim, ctx.action_dim);
  if (dir.empty()) {
    if (joint_level(ctx.robot)) {
      Method m;
      m.name = "stand";
      m.kind = MethodKind::stand;
      s.methods_.push_back(m);
    } else {
      for (const auto& name : sim::strategy_names()) {
        Method m;
        m.name = name;
        m.kind = MethodKind::scripted;
        m.strategy = name;
        s.methods_.push_back(m);
      }
    }
    return s;
  }

  const std::string where = manifest_path(dir);
  DeployManifest man = read_manifest(dir);
  if (man.robot != ctx.robot)
    throw_input(where, "robot", shown(man.robot), "the console's robot is '" + ctx.robot + "' (console.robot)");
  if (!man.opponent.empty() && man.opponent != ctx.opponent)
    throw_input(where, "opponent", shown(man.opponent), "the console's opponent model is '" + ctx.opponent + "'");
  if (man.variant != ctx.variant)
    throw_input(where, "variant", shown(man.variant), "the console plays '" + ctx.variant + "' (game.variant)");

  bool any_filtered = std::any_of(man.methods.begin(), man.methods.end(),
                                  [](const ManifestMethod& e) { return e.filtered; });
  if (any_filtered) {
    const std::string fdir = (fs::path(dir) / "filter").string();
    filter::FilterMeta want;
    want.robot = ctx.robot;
    want.opponent = ctx.opponent;
    want.obs_dim = ctx.filter_obs_dim;
    want.act_dim = ctx.action_dim;
    want.opp_dim = ctx.opponent_action_dim;
    if (ctx.filter.kind == "identity")
      throw_input(where, "filtered", "true",
                  "filtered methods need a learned filter, but filter.kind is 'identity'");
    s.deploy_filter_ = filter::load_filter(fdir, ctx.filter, want);
  }

  for (size_t i = 0; i < man.methods.size(); ++i) {
    const auto& e = man.methods[i];
    const std::string file = (fs::path(dir) / e.file).string();
    nn::Checkpoint ck = nn::Checkpoint::load(file);
    Method m;
    m.name = e.name;
    m.kind = MethodKind::policy;
    m.filtered = e.filtered;
    for (int seat = 0; seat < 2; ++seat) {
      std::string prefix = "seat" + std::to_string(seat);
      if (!ck.has(prefix + "/method")) continue;
      auto pol = std::make_shared<policy::TaskPolicy>(policy::TaskPolicy::load(ck, prefix));
      policy::PolicyMeta want;
      want.robot = ctx.robot;
      want.variant = ctx.variant;
      want.player = seat;
      want.obs_dim = ctx.policy_obs_dim;
      want.act_dim = ctx.action_dim;
      pol->check_compatible(want, file + " (" + prefix + ")");
      m.seat[size_t(seat)] = pol;
    }
    if (!m.seat[0] && !m.seat[1])
      throw_input(where, "methods[" + std::to_string(i) + "].file", shown(e.file),
                  "the checkpoint has no task policy (no 'seat0' or 'seat1' entries)");
    s.methods_.push_back(std::move(m));
  }
  return s;
}

const Method* MethodSet::find(const std::string& name) const {
  for (const auto& m : methods_)
    if (m.name == name) return &m;
  return nullptr;
}

std::vector<std::string> MethodSet::names() const {
  std::vector<std::string> v;
  for (const auto& m : methods_) v.push_back(m.name);
  return v;
}

std::shared_ptr<const filter::SafetyFilter> MethodSet::filter_for(const Method& m) const {
  return m.filtered && deploy_filter_ ? deploy_filter_ : identity_;
}

}  // namespace s2c::console
