// The PPO update of one player (CleanRL's order of operations): per epoch a
// shuffled split into minibatches; per minibatch advantage normalization, the
// clipped surrogate, the clipped value loss, an entropy bonus, one global
// gradient-norm clip and Adam steps. A cost critic is fitted the same way when
// the method has one; a method with a trust-region actor step (CPO,
// SafeMethod::trust_region) takes it after, in place of the PPO actor loss.
#pragma once

#include "backend/nn/eigen.h"

#include <functional>
#include <string>
#include <vector>

#include "backend/base/rng.h"
#include "backend/dist/shards.h"
#include "training/ppo/agent.h"
#include "training/safe/method.h"

namespace s2c::ppo {

// One player's samples of an iteration, one column per sample.
struct Batch {
  Eigen::MatrixXf obs;      // normalized observations (obs_dim x B)
  Eigen::MatrixXf actions;  // sampled (unclipped) actions (act_dim x B)
  Eigen::VectorXf logp, values, returns, adv;
  Eigen::VectorXf cost_values, cost_returns, cost_adv;
  Eigen::Index size() const { return obs.cols(); }
};

struct UpdateStats {
  double policy_loss = 0, value_loss = 0, cost_value_loss = 0, entropy = 0, approx_kl = 0,
         clipfrac = 0, grad_norm = 0;
  int epochs = 0;
  safe::ActorStepStats actor_step;
};

UpdateStats ppo_update(Agent& agent, const Batch& batch, const PpoConfig& c, double learning_rate,
                       safe::SafeMethod& method, const safe::IterationCosts& costs, Rng& rng);

// The data-parallel update (train.ppo.shards S > 1; docs/CLUSTER.md). The
// learner's samples are split into S shards (`mine`: this process's, in shard
// order, each with its own permutation stream). Per epoch each shard shuffles
// its own samples and cuts them into `minibatches` parts; the k-th minibatch
// of the update is the union of every shard's k-th part (every sample used).
// Its advantages are normalized with the union's mean and deviation, and its
// gradient is the sum, in shard order, of the shards' gradients of the
// union's mean loss; then one norm clip and the Adam steps, as ppo_update.
// `exchange` moves what the shards share (below). Every process computes
// the same sums in the same order, so the parameters agree bit for bit
// whatever the number of processes. A method with a trust-region actor step
// (CPO): the critics train so by minibatch, without the PPO actor loss; then
// its step_sharded over the whole batch (advantages normalized over every
// shard, `costs` those of the whole batch), each of its means a sum over the
// shards through `exchange`.
struct ShardBatch {
  const Batch* batch = nullptr;
  Rng* rng = nullptr;
};
using ShardExchange = dist::ShardExchange;  // dist::ShardGroup::exchange() in the trainer
UpdateStats ppo_update_sharded(Agent& agent, const std::vector<ShardBatch>& mine, const PpoConfig& c,
                               double learning_rate, safe::SafeMethod& method, const safe::IterationCosts& costs,
                               const ShardExchange& exchange);

}  // namespace s2c::ppo
