// Two-player soft actor-critic on the safety game (ISAACS; ALGORITHMS.md
// section 3). Networks: twin critic Q(x, u, d) with targets, fallback actor
// pi_c(u | x) (the ego, maximizing safety), adversary pi_d(d | x, u) (the
// opponent's worst response to the ego's action), tanh-squashed Gaussians,
// temperatures per player. x is the filter observation normalized by `norm`.
//   critic:   y = (1 - gamma) g' + gamma min(g', V'),  y = g' when terminal,
//             V' = min(Q1', Q2')(x', u', d') - alpha_c log pi_c(u'|x') + alpha_d log pi_d(d'|x', u')
//             loss 1/2 sum_i MSE(Q_i, y)
//   fallback: mean(alpha_c log pi_c - minQ(x, u~pi_c, tanh(mu_d(x, u))))   (through the adversary)
//   adversary: mean(alpha_d log pi_d + minQ(x, u, d~pi_d(x, u)))           (u from pi_c, held)
//   temperatures: target entropy -dim, floor alpha_floor.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "backend/base/rng.h"
#include "backend/dist/shards.h"
#include "backend/filter/networks.h"
#include "backend/nn/checkpoint.h"
#include "backend/nn/distributions.h"
#include "backend/nn/mlp.h"
#include "backend/nn/normalizer.h"
#include "backend/nn/optim.h"
#include "training/synthesis/config.h"

namespace s2c::synthesis {

// The avoid backup for one transition.
inline double avoid_target(double g_next, double v_next, double gamma, bool terminal) {
  if (terminal) return g_next;
  return (1.0 - gamma) * g_next + gamma * std::min(g_next, v_next);
}

// A minibatch of transitions, one column per sample (observations raw).
struct Transitions {
  Eigen::MatrixXf obs, u, d, next_obs;
  Eigen::RowVectorXf g_next, terminal;
};

class ReplayBuffer {
 public:
  ReplayBuffer(int64_t capacity, int obs_dim, int act_dim, int adv_dim);
  void add(const float* obs, const float* u, const float* d, const float* next_obs, float g_next,
           bool terminal);
  int64_t size() const { return size_; }
  void sample(int batch, Rng& rng, Transitions& out) const;
  void save(nn::Checkpoint& ck, const std::string& prefix) const;
  void load(const nn::Checkpoint& ck, const std::string& prefix);

 private:
  int64_t cap_, size_ = 0, head_ = 0;
  int O, A, D;
  std::vector<float> obs_, u_, d_, next_, g_, term_;
};

struct SacStats {
  double critic_loss = 0, fallback_loss = 0, adversary_loss = 0, alpha_c = 0, alpha_d = 0, q_mean = 0;
};

class SafetyAgents {
 public:
  SafetyAgents(int obs_dim, int act_dim, int adv_dim, const SynthesisConfig& c, Rng& rng);

  // Actions for a batch of raw observations (obs_dim x B).
  void fallback_act(const Eigen::Ref<const Eigen::MatrixXf>& obs_raw, bool stochastic, Rng& rng,
                    Eigen::MatrixXf& u);
  void adversary_act(const Eigen::Ref<const Eigen::MatrixXf>& obs_raw, const Eigen::MatrixXf& u,
                     bool stochastic, Rng& rng, Eigen::MatrixXf& d);
  // Robust value V(x) = minQ(x, pi_safe(x), pi_d(x, pi_safe(x))) (deterministic actors).
  Eigen::RowVectorXf value(const Eigen::Ref<const Eigen::MatrixXf>& obs_raw);

  // One gradient step of every network on one minibatch, drawing from `rng`.
  SacStats update(const Transitions& batch, double gamma, Rng& rng);

  // The data-parallel form (docs/CLUSTER.md, "Run level"): the minibatch is
  // the union of every shard's part (`total` samples in all). `mine` are this
  // process's shards' parts, in shard order, each with its shard's stream;
  // `exchange` sums one vector per shard in shard order on every process
  // (dist::ShardGroup::exchange()). Each shard computes its part of
  // the gradient of the union's mean losses; every process sums the shards'
  // gradients and loss sums in shard order and takes the same Adam steps, so
  // the networks are the same bits on every process whatever the number of
  // processes. Two exchanges: the critics' gradients, then (with the stepped
  // critics) the fallback's, the adversary's and the temperatures'. One part
  // holding the whole minibatch is update() above, bit for bit.
  struct Part {
    const Transitions* batch;
    Rng* rng;
  };
  SacStats update(const std::vector<Part>& mine, int64_t total, double gamma, const dist::ShardExchange& exchange);
  void reset_temperatures();
  void update_normalizer(const Eigen::Ref<const Eigen::MatrixXf>& obs_raw) { norm_.update(obs_raw); }

  // The deployable filter networks (copies; the normalizer frozen).
  std::shared_ptr<filter::SafetyNetworks> export_networks(const filter::FilterMeta& meta) const;
  void save(nn::Checkpoint& ck, const std::string& prefix) const;
  void load(const nn::Checkpoint& ck, const std::string& prefix);
  int64_t updates() const { return updates_; }

 private:
  void normalize(const Eigen::Ref<const Eigen::MatrixXf>& raw, Eigen::MatrixXf& x) const;
  // minQ over the twin (or target twin) at [x; u; d]; also which one is smaller.
  Eigen::RowVectorXf min_q(bool target, const Eigen::MatrixXf& xud, std::vector<uint8_t>* first);

  const SynthesisConfig& c_;
  int O, A, D;
  nn::Mlp q1_, q2_, q1t_, q2t_, fallback_, adversary_;
  nn::RunningNormalizer norm_;
  nn::Adam q1_opt_, q2_opt_, fb_opt_, adv_opt_, ac_opt_, ad_opt_;
  Eigen::VectorXf log_alpha_c_, log_alpha_d_;
  nn::TanhGaussian dist_;
  nn::Mlp::Workspace w1_, w2_, wf_, wa_, wt_;
  int64_t updates_ = 0;
};

}  // namespace s2c::synthesis
