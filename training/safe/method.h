// The safe-RL methods of stage 2 as plug-ins of one IPPO trainer. The paper
// trains S2C and all four baselines with the same IPPO algorithm, networks and
// schedule; a method only decides
//   - the game it trains in: absorbing (a violation ends the episode, +-rho:
//     the safety-critical game itself) or continuing (violations are costs
//     and play goes on),
//   - whether its dynamics contain the safety filter (S2C),
//   - how costs enter: reward penalty, Lagrange multiplier, or CPO's
//     constrained trust-region step (the optional TrustRegionStep).
// A method is a folder training/safe/NAME/ and one line in registry.cpp
// (training/safe/registry.h).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "backend/nn/eigen.h"

#include "backend/nn/checkpoint.h"
#include "backend/nn/mlp.h"
#include "backend/sim/env.h"
#include "training/safe/config.h"
#include "training/safe/registry.h"

namespace s2c::safe {

// What the trainer measured in one iteration for one player.
struct IterationCosts {
  double episode_cost = 0;   // mean violation steps per finished episode (J_C)
  int episodes = 0;          // finished episodes it was measured on
  double mean_episode_length = 1;
};

// The statistics of a trust-region actor step.
struct ActorStepStats {
  double kl = 0;
  int optim_case = -1;
  int backtracks = 0;
  bool accepted = false;
};

// One player's whole batch of an iteration, as a trust-region step reads it.
struct TrustRegionBatch {
  const Eigen::MatrixXf& obs;       // normalized observations (obs_dim x B)
  const Eigen::MatrixXf& actions;   // sampled actions (act_dim x B)
  const Eigen::VectorXf& logp_old;  // their log-probabilities under the rollout's policy
  const Eigen::VectorXf& adv;       // reward advantages (normalized)
  const Eigen::VectorXf& cost_adv;  // cost advantages (centred)
  const IterationCosts& costs;
};

// Sums over every shard of a data-parallel run (train.ppo.shards), in shard
// order and the same on every rank: one vector per shard of this process in
// (in shard order), the total over all shards out.
using ShardSum = std::function<Eigen::VectorXd(const std::vector<Eigen::VectorXd>&)>;

// An optional capability of a method (CPO): its own actor step over the
// whole batch in place of PPO's clipped surrogate. The trainer then skips the
// PPO actor loss (the critics still train by minibatch epochs) and calls
// step once per iteration, after them.
class TrustRegionStep {
 public:
  virtual ~TrustRegionStep() = default;
  // Moves the mean network `actor` and `log_std` in place.
  virtual ActorStepStats step(nn::Mlp& actor, Eigen::VectorXf& log_std, const TrustRegionBatch& batch) = 0;
  // The same step when the batch is split into shards (a data-parallel run):
  // `mine` holds this process's shards' parts in shard order (advantages
  // already normalized and centred over all shards, the costs those of the
  // whole batch), `total` the samples of all shards, and every mean over the
  // batch is taken as a sum over the shards (`sum`) divided by `total`. The
  // result is the same bits on any number of ranks that divides the shards
  // (not the same bits as step() on one unsplit batch: other sums).
  virtual ActorStepStats step_sharded(nn::Mlp& actor, Eigen::VectorXf& log_std,
                                      const std::vector<TrustRegionBatch>& mine, Eigen::Index total,
                                      const ShardSum& sum) = 0;
};

class SafeMethod {
 public:
  virtual ~SafeMethod() = default;
  virtual std::string name() const = 0;
  // The game it trains in (sim::EnvOptions, by designated initializers).
  virtual sim::EnvOptions env_options() const = 0;
  // Whether its dynamics contain the S2C filter (the trainer wraps each seat).
  virtual bool filtered() const { return false; }
  virtual bool uses_cost_critic() const { return false; }
  // The reward a learner trains on, from the game reward (plus shaping) and the cost.
  virtual double reward(double r, double /*cost*/) const { return r; }
  // Once per iteration, before the policy update (the Lagrange multiplier update).
  virtual void before_update(const IterationCosts&) {}
  // Combines advantages in place into `adv` (PPO-Lagrangian).
  virtual void combine(Eigen::VectorXf& /*adv*/, const Eigen::VectorXf& /*cost_adv*/) const {}
  // Progress-line and CSV metrics, e.g. {"lambda", "0.31"}.
  virtual std::vector<std::pair<std::string, double>> metrics() const { return {}; }
  virtual void save(nn::Checkpoint&, const std::string& /*prefix*/) const {}
  virtual void load(const nn::Checkpoint&, const std::string& /*prefix*/) {}
  // Its trust-region actor step (CPO), nullptr for a PPO actor.
  virtual TrustRegionStep* trust_region() { return nullptr; }
};

}  // namespace s2c::safe
