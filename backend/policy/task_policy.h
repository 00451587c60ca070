// A trained task policy as deployed: observation normalizer, Gaussian actor
// (mean network + state-independent log-std) and the metadata that says which
// seat, robot and observation layout it was trained for. Used by the trainer's
// opponent pool, the tournament and the console.
#pragma once

#include <memory>
#include <string>

#include "backend/base/rng.h"
#include "backend/nn/checkpoint.h"
#include "backend/nn/mlp.h"
#include "backend/nn/normalizer.h"

namespace s2c::policy {

// Bump when sim/observation.h changes the policy layout.
inline constexpr const char* kPolicyObsLayout = "policy-obs-v1";

struct PolicyMeta {
  std::string method;   // s2c, et, nom, cpo, lag
  std::string robot;    // ego robot model
  std::string variant;  // game variant
  int player = 0;       // seat (0 attacks in the asymmetric game)
  std::string layout = kPolicyObsLayout;
  int obs_dim = 0, act_dim = 0;
  int64_t iteration = 0;  // training iteration of the snapshot
};

class TaskPolicy {
 public:
  TaskPolicy() = default;
  TaskPolicy(PolicyMeta meta, nn::Mlp actor, Eigen::VectorXf log_std, nn::RunningNormalizer norm);

  const PolicyMeta& meta() const { return meta_; }
  PolicyMeta& meta() { return meta_; }
  const nn::Mlp& actor() const { return actor_; }
  const Eigen::VectorXf& log_std() const { return log_std_; }
  const nn::RunningNormalizer& normalizer() const { return norm_; }

  // Batched: raw observations (obs_dim x B) -> actions (act_dim x B) in
  // [-1, 1]: the mean (deterministic) or a Gaussian sample (rng), clipped.
  void act(const Eigen::Ref<const Eigen::MatrixXf>& obs, bool deterministic, Rng* rng,
           Eigen::MatrixXf& actions, nn::Mlp::Workspace& ws) const;
  // One observation, deterministic, without allocation after warm-up.
  struct Scratch {
    Eigen::VectorXf x;
    nn::Mlp::SingleWorkspace ws;
  };
  void act1(const float* obs, float* action, Scratch& s) const;

  void save(nn::Checkpoint& ck, const std::string& prefix) const;
  static TaskPolicy load(const nn::Checkpoint& ck, const std::string& prefix);
  // InputError unless this policy fits the seat/robot/layout asked for.
  void check_compatible(const PolicyMeta& want, const std::string& where) const;

 private:
  PolicyMeta meta_;
  nn::Mlp actor_;
  Eigen::VectorXf log_std_;
  nn::RunningNormalizer norm_;
};

}  // namespace s2c::policy
