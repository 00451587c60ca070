// The methods an operator can arm in the console, and the deploy folder they
// come from (docs/CONSOLE.md, "Deploy folder"):
//
//   DEPLOY/manifest.json   {"format": "s2c-deploy-v1", "robot": "go2",
//                           "opponent": "human", "variant": "asymmetric",
//                           "methods": [{"name": "s2c", "file": "policies/s2c.ckpt",
//                                        "filtered": true}, ...]}
//   DEPLOY/policies/*.ckpt task policies (policy::TaskPolicy under "seat0"/"seat1")
//   DEPLOY/filter/         the stage-1 filter folder (networks.ckpt, filter.yaml)
//
// A filtered method runs behind the deploy folder's filter (the same filter
// the policy was trained in, for S2C; the † variants of the baselines);
// others behind the identity filter. Without a deploy folder the console
// offers built-ins that need no training: every scripted strategy for a
// planar robot, "stand" (hold the default pose) for go2.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "backend/filter/filter.h"
#include "backend/policy/manifest.h"
#include "backend/policy/task_policy.h"

namespace s2c::console {

// The deploy manifest's format lives beside the policies it lists
// (backend/policy/manifest.h): the experiment writes it, the console reads it.
using policy::DeployManifest;
using policy::kDeployFormat;
using policy::kMaxManifestBytes;
using policy::kMaxManifestDepth;
using policy::kMaxManifestMethods;
using policy::ManifestMethod;
using policy::read_manifest;
using policy::valid_method_name;
using policy::write_manifest;

enum class MethodKind { policy, scripted, stand };

struct Method {
  std::string name;
  MethodKind kind = MethodKind::stand;
  bool filtered = false;
  std::string strategy;  // scripted: the strategy name (sim/scripted.h)
  std::array<std::shared_ptr<const policy::TaskPolicy>, 2> seat;  // policy: per seat (null: none)
  // Whether the robot can play seat `s` with this method.
  bool plays(int s) const { return kind != MethodKind::policy || seat[size_t(s)] != nullptr; }
};

// What the loaded methods must fit.
struct MethodContext {
  std::string robot;       // robot model name (go2 | planar)
  std::string opponent;    // the human's model name
  std::string variant;     // game variant
  int policy_obs_dim = 0;  // sim::policy_obs_dim of the robot
  int filter_obs_dim = 0;  // sim::filter_obs_dim of the robot
  int action_dim = 0;
  int opponent_action_dim = 0;
  filter::FilterParams filter;  // how the deploy filter is applied (section `filter`)
};

class MethodSet {
 public:
  // deploy_dir "" -> built-ins. InputError naming the file and field when a
  // manifest, checkpoint or filter does not fit the context.
  static MethodSet load(const std::string& deploy_dir, const MethodContext& ctx);

  const Method* find(const std::string& name) const;
  std::vector<std::string> names() const;
  const std::vector<Method>& methods() const { return methods_; }
  // The filter for a method: the deploy filter when filtered, else identity.
  std::shared_ptr<const filter::SafetyFilter> filter_for(const Method& m) const;
  const std::string& deploy_dir() const { return dir_; }

 private:
  std::string dir_;
  std::vector<Method> methods_;
  std::shared_ptr<const filter::SafetyFilter> deploy_filter_, identity_;
};

}  // namespace s2c::console
