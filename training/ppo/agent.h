// One player's learner: Gaussian actor (mean network + state-independent
// log-std), critic, optional cost critic (PPO-Lagrangian, CPO), observation
// normalizer and their Adam optimizers. Initialization as CleanRL: orthogonal,
// gain sqrt(2) hidden, 0.01 policy head, 1.0 value heads.
#pragma once

#include <string>

#include "backend/nn/checkpoint.h"
#include "backend/nn/mlp.h"
#include "backend/nn/normalizer.h"
#include "backend/nn/optim.h"
#include "backend/policy/task_policy.h"
#include "training/ppo/config.h"

namespace s2c::ppo {

struct Agent {
  Agent() = default;
  Agent(int obs_dim, int act_dim, const PpoConfig& c, bool cost_critic, Rng& rng);

  int obs_dim = 0, act_dim = 0;
  bool has_cost_critic = false;
  nn::Mlp actor, critic, cost_critic;
  Eigen::VectorXf log_std;
  nn::RunningNormalizer norm;
  nn::Adam actor_opt, log_std_opt, critic_opt, cost_opt;

  // The deployable policy (copies the actor, log-std and normalizer).
  policy::TaskPolicy policy(const policy::PolicyMeta& meta) const;
  // Full training state (networks, normalizer, optimizers).
  void save(nn::Checkpoint& ck, const std::string& prefix) const;
  void load(const nn::Checkpoint& ck, const std::string& prefix);
};

}  // namespace s2c::ppo
