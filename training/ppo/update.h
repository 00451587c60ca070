// The PPO update of one player (CleanRL's order of operations): per epoch a
// shuffled split into minibatches; per minibatch advantage normalization, the
// clipped surrogate, the clipped value loss, an entropy bonus, one global
// gradient-norm clip and Adam steps. A cost critic is fitted the same way when
// the method has one; methods with their own actor step (CPO) take it after.
#pragma once

#include "backend/nn/eigen.h"

#include "backend/base/rng.h"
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

UpdateStats ppo_update(Agent& agent, const Batch& batch, const PpoConfig& c, double lr,
                       safe::SafeMethod& method, const safe::IterationCosts& costs, Rng& rng);

}  // namespace s2c::ppo
