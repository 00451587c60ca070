#include "training/ppo/update.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "backend/base/blob.h"
#include "backend/nn/distributions.h"
#include "backend/nn/optim.h"

namespace s2c::ppo {
namespace {

using Eigen::Index;
using Eigen::MatrixXf;
using Eigen::RowVectorXf;
using Eigen::VectorXf;

void gather(const MatrixXf& src, const std::vector<Index>& idx, Index b0, Index n, MatrixXf& dst) {
  dst.resize(src.rows(), n);
  for (Index j = 0; j < n; ++j) dst.col(j) = src.col(idx[size_t(b0 + j)]);
}
void gather(const VectorXf& src, const std::vector<Index>& idx, Index b0, Index n, VectorXf& dst) {
  dst.resize(n);
  for (Index j = 0; j < n; ++j) dst[j] = src[idx[size_t(b0 + j)]];
}

// Clipped value loss 0.5 max((v - R)^2, (v_clip - R)^2) (or plain 0.5 (v - R)^2)
// of a shard of a minibatch of `total` samples: returns the sum of the shard's
// losses; writes dL/dv (1 x n) of the union's mean loss, scaled by `scale`.
double value_loss_sum(const RowVectorXf& v, const VectorXf& v_old, const VectorXf& ret, double clip,
                      bool clipped, double scale, Index total, MatrixXf& dv) {
  const Index n = v.size();
  dv.resize(1, n);
  double loss = 0;
  for (Index j = 0; j < n; ++j) {
    double e = v[j] - ret[j];
    double l = 0.5 * e * e, g = e;
    if (clipped) {
      double vc = v_old[j] + std::clamp(double(v[j] - v_old[j]), -clip, clip);
      double ec = vc - ret[j];
      double lc = 0.5 * ec * ec;
      if (lc > l) {
        l = lc;
        g = std::fabs(v[j] - v_old[j]) < clip ? ec : 0.0;
      }
    }
    loss += l;
    dv(0, j) = float(scale * g / double(total));
  }
  return loss;
}

// The same over a whole minibatch: returns the mean loss.
double value_loss(const RowVectorXf& v, const VectorXf& v_old, const VectorXf& ret, double clip,
                  bool clipped, double scale, MatrixXf& dv) {
  const Index n = v.size();
  return value_loss_sum(v, v_old, ret, clip, clipped, scale, n, dv) / n;
}

// One global norm over the agent's parameters, as one optimizer would see
// them; scales the three gradients down to max_norm (when > 0) and returns
// the norm before clipping.
double clip_global_norm(double max_norm, VectorXf& g_actor, VectorXf& g_ls, VectorXf& g_critic) {
  const double n2 = g_actor.squaredNorm() + g_ls.squaredNorm() + g_critic.squaredNorm();  // as a float sum, then double
  const double norm = std::sqrt(n2);
  if (max_norm > 0 && norm > max_norm) {
    const float s = float(max_norm / (norm + 1e-6));
    g_actor *= s;
    g_ls *= s;
    g_critic *= s;
  }
  return norm;
}

}  // namespace

UpdateStats ppo_update(Agent& ag, const Batch& b, const PpoConfig& c, double learning_rate,
                       safe::SafeMethod& method, const safe::IterationCosts& costs, Rng& rng) {
  UpdateStats st;
  const Index B = b.size();
  if (B == 0) return st;
  for (nn::Adam* o : {&ag.actor_opt, &ag.log_std_opt, &ag.critic_opt, &ag.cost_opt}) o->set_lr(learning_rate);
  const bool cost = method.uses_cost_critic() && ag.has_cost_critic;
  safe::TrustRegionStep* trust_region = method.trust_region();
  const bool ppo_actor = trust_region == nullptr;
  VectorXf cost_adv;
  if (cost) cost_adv = b.cost_adv.array() - b.cost_adv.mean();  // centred, not scaled

  std::vector<Index> idx(static_cast<size_t>(B));
  std::iota(idx.begin(), idx.end(), Index(0));
  const Index mb = std::max<Index>(1, B / c.minibatches);
  MatrixXf X, Aa, dmean, dv;
  VectorXf logp_old, adv, vold, ret, cadv, cvold, cret;
  VectorXf g_actor(ag.actor.num_params()), g_critic(ag.critic.num_params()), g_ls(ag.act_dim);
  VectorXf g_cost = cost ? VectorXf(ag.cost_critic.num_params()) : VectorXf();
  nn::Mlp::Workspace ws_a, ws_c, ws_cc;
  double n_mb = 0;
  bool stop = false;
  for (int epoch = 0; epoch < c.epochs && !stop; ++epoch) {
    for (Index i = B - 1; i > 0; --i) std::swap(idx[size_t(i)], idx[size_t(rng.below(uint64_t(i + 1)))]);
    double epoch_kl = 0;
    int epoch_mb = 0;
    for (Index b0 = 0; b0 + mb <= B; b0 += mb) {
      gather(b.obs, idx, b0, mb, X);
      gather(b.values, idx, b0, mb, vold);
      gather(b.returns, idx, b0, mb, ret);
      g_actor.setZero();
      g_ls.setZero();
      g_critic.setZero();
      // Actor: clipped surrogate on normalized (and, for Lag, combined) advantages.
      if (ppo_actor) {
        gather(b.actions, idx, b0, mb, Aa);
        gather(b.logp, idx, b0, mb, logp_old);
        gather(b.adv, idx, b0, mb, adv);
        float m = adv.mean();
        float sd = std::sqrt((adv.array() - m).square().mean());
        adv = (adv.array() - m) / (sd + 1e-8f);
        if (cost) {
          gather(cost_adv, idx, b0, mb, cadv);
          method.combine(adv, cadv);
        }
        const MatrixXf& mean = ag.actor.forward(X, ws_a);
        RowVectorXf logp = nn::DiagGaussian::log_prob(mean, ag.log_std, Aa);
        RowVectorXf w(mb);
        double pl = 0, kl = 0, cf = 0;
        for (Index j = 0; j < mb; ++j) {
          double log_ratio = double(logp[j]) - logp_old[j];
          double ratio = std::exp(log_ratio);
          double a = adv[j];
          double s1 = ratio * a, s2 = std::clamp(ratio, 1 - c.clip, 1 + c.clip) * a;
          pl += -std::min(s1, s2);
          // d(-min)/dlogp = -ratio * a where the unclipped term is active.
          w[j] = (s1 <= s2) ? float(-ratio * a / mb) : 0.f;
          kl += (ratio - 1) - log_ratio;
          cf += std::fabs(ratio - 1) > c.clip;
        }
        dmean = MatrixXf::Zero(ag.act_dim, mb);
        nn::DiagGaussian::log_prob_backward(mean, ag.log_std, Aa, w, dmean, g_ls);
        if (c.ent_coef > 0)
          nn::DiagGaussian::entropy_backward(ag.log_std, float(-c.ent_coef), g_ls);
        ag.actor.backward_into(ws_a, dmean, g_actor.data());
        st.policy_loss += pl / mb;
        st.approx_kl += kl / mb;
        st.clipfrac += cf / mb;
        epoch_kl += kl / mb;
      }
      // Critic.
      const MatrixXf& v = ag.critic.forward(X, ws_c);
      st.value_loss += value_loss(v.row(0), vold, ret, c.clip, c.clip_value, c.vf_coef, dv);
      ag.critic.backward_into(ws_c, dv, g_critic.data());
      // One global norm over the agent's parameters, as one optimizer would see them.
      st.grad_norm += clip_global_norm(c.max_grad_norm, g_actor, g_ls, g_critic);
      if (ppo_actor) {
        ag.actor_opt.step(ag.actor.params(), g_actor);
        ag.log_std_opt.step(ag.log_std, g_ls);
      }
      ag.critic_opt.step(ag.critic.params(), g_critic);
      if (cost) {
        gather(b.cost_values, idx, b0, mb, cvold);
        gather(b.cost_returns, idx, b0, mb, cret);
        g_cost.setZero();
        const MatrixXf& cv = ag.cost_critic.forward(X, ws_cc);
        // Not clipped: cost returns keep their units (violation steps), and a
        // clip of `clip` per update would make the cost critic lag far behind.
        st.cost_value_loss += value_loss(cv.row(0), cvold, cret, c.clip, false, c.vf_coef, dv);
        ag.cost_critic.backward_into(ws_cc, dv, g_cost.data());
        nn::clip_grad_norm(g_cost, float(c.max_grad_norm > 0 ? c.max_grad_norm : 1e30));
        ag.cost_opt.step(ag.cost_critic.params(), g_cost);
      }
      ++n_mb;
      ++epoch_mb;
    }
    ++st.epochs;
    if (c.target_kl > 0 && ppo_actor && epoch_mb > 0 && epoch_kl / epoch_mb > c.target_kl) stop = true;
  }
  if (n_mb > 0) {
    for (double* x : {&st.policy_loss, &st.value_loss, &st.cost_value_loss, &st.approx_kl,
                      &st.clipfrac, &st.grad_norm})
      *x /= n_mb;
  }
  st.entropy = nn::DiagGaussian::entropy(ag.log_std);
  if (!ppo_actor) {
    VectorXf a = b.adv;
    float m = a.mean(), sd = std::sqrt((a.array() - m).square().mean());
    a = (a.array() - m) / (sd + 1e-8f);
    VectorXf ca = cost ? cost_adv : VectorXf::Zero(B);
    const safe::TrustRegionBatch batch{.obs = b.obs, .actions = b.actions, .logp_old = b.logp, .adv = a,
                                       .cost_adv = ca, .costs = costs};
    st.actor_step = trust_region->step(ag.actor, ag.log_std, batch);
    st.approx_kl = st.actor_step.kl;
  }
  return st;
}

UpdateStats ppo_update_sharded(Agent& ag, const std::vector<ShardBatch>& mine, const PpoConfig& c,
                               double learning_rate, safe::SafeMethod& method, const safe::IterationCosts& costs,
                               const ShardExchange& exchange) {
  safe::TrustRegionStep* trust_region = method.trust_region();
  const bool ppo_actor = trust_region == nullptr;
  UpdateStats st;
  for (nn::Adam* o : {&ag.actor_opt, &ag.log_std_opt, &ag.critic_opt, &ag.cost_opt}) o->set_lr(learning_rate);
  const bool cost = method.uses_cost_critic() && ag.has_cost_critic;
  // Every shard's sample count and cost-advantage sum (the cost advantages
  // are centred on the mean over all shards).
  std::vector<std::string> out;
  for (const ShardBatch& sb : mine) {
    BlobWriter w;
    w.put<int64_t>(sb.batch->size());
    double cs = 0;
    if (cost)
      for (Index j = 0; j < sb.batch->size(); ++j) cs += double(sb.batch->cost_adv[j]);
    w.put<double>(cs);
    out.push_back(w.take());
  }
  std::vector<std::string> all = exchange.gather(std::move(out));
  std::vector<Index> sizes;
  Index B = 0;
  double cost_sum = 0;
  for (const std::string& m : all) {
    BlobReader r(m);
    sizes.push_back(Index(r.get<int64_t>()));
    cost_sum += r.get<double>();
    B += sizes.back();
  }
  if (B == 0) return st;
  const float cost_mean = float(cost_sum / double(B));
  const int M = c.minibatches;
  auto part = [M](Index n, int k, Index& b0, Index& len) {
    b0 = n * k / M;
    len = n * (k + 1) / M - b0;
  };
  struct Local {
    std::vector<Index> idx;
    VectorXf cost_adv, adv;
    Index b0 = 0, n = 0;
  };
  std::vector<Local> loc(mine.size());
  for (size_t s = 0; s < mine.size(); ++s) {
    loc[s].idx.resize(size_t(mine[s].batch->size()));
    std::iota(loc[s].idx.begin(), loc[s].idx.end(), Index(0));
    if (cost) loc[s].cost_adv = mine[s].batch->cost_adv.array() - cost_mean;
  }
  const Index Pa = ag.actor.num_params(), Pc = ag.critic.num_params(),
              Pcc = cost ? ag.cost_critic.num_params() : 0;
  VectorXf g_actor(Pa), g_ls(ag.act_dim), g_critic(Pc), g_cost(Pcc);
  VectorXf ga(Pa), gls(ag.act_dim), gc(Pc), gcc(Pcc);
  MatrixXf X, Aa, dmean, dv;
  VectorXf logp_old, vold, ret, cadv, cvold, cret;
  nn::Mlp::Workspace ws_a, ws_c, ws_cc;
  double n_mb = 0;
  bool stop = false;
  for (int epoch = 0; epoch < c.epochs && !stop; ++epoch) {
    for (size_t s = 0; s < mine.size(); ++s) {
      std::vector<Index>& idx = loc[s].idx;
      Rng& rng = *mine[s].rng;
      for (Index i = Index(idx.size()) - 1; i > 0; --i)
        std::swap(idx[size_t(i)], idx[size_t(rng.below(uint64_t(i + 1)))]);
    }
    // Every minibatch's advantage sums of this epoch (one exchange per epoch):
    // the union's mean and deviation normalize its advantages (the PPO actor's
    // loss only: a trust-region step normalizes over the whole batch).
    out.clear();
    for (size_t s = 0; s < mine.size(); ++s) {
      BlobWriter w;
      for (int k = 0; k < M; ++k) {
        Local& L = loc[s];
        part(mine[s].batch->size(), k, L.b0, L.n);
        double sum = 0, sq = 0;
        for (Index j = 0; j < L.n; ++j) {
          const double a = double(mine[s].batch->adv[L.idx[size_t(L.b0 + j)]]);
          sum += a;
          sq += a * a;
        }
        w.put(sum);
        w.put(sq);
      }
      out.push_back(w.take());
    }
    all = exchange.gather(std::move(out));
    std::vector<double> adv_sum(size_t(M), 0.0), adv_sq(size_t(M), 0.0);
    for (const std::string& m : all) {
      BlobReader r(m);
      for (int k = 0; k < M; ++k) {
        adv_sum[size_t(k)] += r.get<double>();
        adv_sq[size_t(k)] += r.get<double>();
      }
    }
    double epoch_kl = 0;
    int epoch_mb = 0;
    for (int k = 0; k < M; ++k) {
      Index total = 0;
      for (Index n : sizes) {
        Index b0, len;
        part(n, k, b0, len);
        total += len;
      }
      if (total == 0) continue;
      for (size_t s = 0; s < mine.size(); ++s) {
        Local& L = loc[s];
        part(mine[s].batch->size(), k, L.b0, L.n);
        gather(mine[s].batch->adv, L.idx, L.b0, L.n, L.adv);
      }
      const double mean_d = adv_sum[size_t(k)] / double(total);
      const float am = float(mean_d),
                  asd = float(std::sqrt(std::max(0.0, adv_sq[size_t(k)] / double(total) - mean_d * mean_d)));
      // Each shard's part of the gradient of the union's mean loss (and of
      // the loss statistics).
      std::vector<std::vector<double>> stats(mine.size());
      std::vector<std::vector<float>> grads(mine.size());
      for (size_t s = 0; s < mine.size(); ++s) {
        const Batch& b = *mine[s].batch;
        Local& L = loc[s];
        ga.setZero();
        gls.setZero();
        gc.setZero();
        gcc.setZero();
        double pl = 0, kl = 0, cf = 0, vl = 0, cvl = 0;
        if (L.n > 0) {
          const Index n = L.n;
          gather(b.obs, L.idx, L.b0, n, X);
          gather(b.values, L.idx, L.b0, n, vold);
          gather(b.returns, L.idx, L.b0, n, ret);
          gather(b.actions, L.idx, L.b0, n, Aa);
          gather(b.logp, L.idx, L.b0, n, logp_old);
          VectorXf adv = (L.adv.array() - am) / (asd + 1e-8f);
          if (cost) {
            gather(L.cost_adv, L.idx, L.b0, n, cadv);
            method.combine(adv, cadv);
          }
          if (ppo_actor) {
          const MatrixXf& mean = ag.actor.forward(X, ws_a);
          RowVectorXf logp = nn::DiagGaussian::log_prob(mean, ag.log_std, Aa);
          RowVectorXf w(n);
          for (Index j = 0; j < n; ++j) {
            double log_ratio = double(logp[j]) - logp_old[j];
            double ratio = std::exp(log_ratio);
            double a = adv[j];
            double s1 = ratio * a, s2 = std::clamp(ratio, 1 - c.clip, 1 + c.clip) * a;
            pl += -std::min(s1, s2);
            w[j] = (s1 <= s2) ? float(-ratio * a / double(total)) : 0.f;
            kl += (ratio - 1) - log_ratio;
            cf += std::fabs(ratio - 1) > c.clip;
          }
          dmean = MatrixXf::Zero(ag.act_dim, n);
          nn::DiagGaussian::log_prob_backward(mean, ag.log_std, Aa, w, dmean, gls);
          ag.actor.backward_into(ws_a, dmean, ga.data());
          }
          const MatrixXf& v = ag.critic.forward(X, ws_c);
          vl = value_loss_sum(v.row(0), vold, ret, c.clip, c.clip_value, c.vf_coef, total, dv);
          ag.critic.backward_into(ws_c, dv, gc.data());
          if (cost) {
            gather(b.cost_values, L.idx, L.b0, n, cvold);
            gather(b.cost_returns, L.idx, L.b0, n, cret);
            const MatrixXf& cv = ag.cost_critic.forward(X, ws_cc);
            cvl = value_loss_sum(cv.row(0), cvold, cret, c.clip, false, c.vf_coef, total, dv);
            ag.cost_critic.backward_into(ws_cc, dv, gcc.data());
          }
        }
        stats[s] = {pl, kl, cf, vl, cvl};
        std::vector<float>& g = grads[s];
        g.resize(size_t(Pa + ag.act_dim + Pc + Pcc));
        float* at = g.data();
        for (const VectorXf* v : {&ga, &gls, &gc, &gcc}) {
          std::copy(v->data(), v->data() + v->size(), at);
          at += v->size();
        }
      }
      // Both sums in shard order (on every process alike).
      const std::vector<double> tot = exchange.sum_doubles(stats);
      const std::vector<float> gsum = exchange.sum_floats(grads);
      const double PL = tot[0], KL = tot[1], CF = tot[2], VL = tot[3], CVL = tot[4];
      {
        const float* at = gsum.data();
        for (VectorXf* v : {&g_actor, &g_ls, &g_critic, &g_cost}) {
          std::copy(at, at + v->size(), v->data());
          at += v->size();
        }
      }
      if (ppo_actor) {
        if (c.ent_coef > 0) nn::DiagGaussian::entropy_backward(ag.log_std, float(-c.ent_coef), g_ls);
        st.grad_norm += clip_global_norm(c.max_grad_norm, g_actor, g_ls, g_critic);
        ag.actor_opt.step(ag.actor.params(), g_actor);
        ag.log_std_opt.step(ag.log_std, g_ls);
      } else {
        // The critic alone (the trust-region step moves the actor below).
        nn::clip_grad_norm(g_critic, float(c.max_grad_norm > 0 ? c.max_grad_norm : 1e30));
      }
      ag.critic_opt.step(ag.critic.params(), g_critic);
      if (cost) {
        nn::clip_grad_norm(g_cost, float(c.max_grad_norm > 0 ? c.max_grad_norm : 1e30));
        ag.cost_opt.step(ag.cost_critic.params(), g_cost);
      }
      const double T = double(total);
      st.policy_loss += PL / T;
      st.approx_kl += KL / T;
      st.clipfrac += CF / T;
      st.value_loss += VL / T;
      st.cost_value_loss += CVL / T;
      epoch_kl += KL / T;
      ++n_mb;
      ++epoch_mb;
    }
    ++st.epochs;
    if (c.target_kl > 0 && ppo_actor && epoch_mb > 0 && epoch_kl / epoch_mb > c.target_kl) stop = true;
  }
  if (n_mb > 0) {
    for (double* x : {&st.policy_loss, &st.value_loss, &st.cost_value_loss, &st.approx_kl,
                      &st.clipfrac, &st.grad_norm})
      *x /= n_mb;
  }
  st.entropy = nn::DiagGaussian::entropy(ag.log_std);
  if (!ppo_actor) {
    // The whole batch's advantages, normalized over every shard (as
    // ppo_update does over its one batch), and the cost advantages centred.
    out.clear();
    for (const ShardBatch& sb : mine) {
      BlobWriter w;
      double sum = 0, sq = 0;
      for (Index j = 0; j < sb.batch->size(); ++j) {
        const double a = double(sb.batch->adv[j]);
        sum += a;
        sq += a * a;
      }
      w.put(sum);
      w.put(sq);
      out.push_back(w.take());
    }
    double sum = 0, sq = 0;
    for (const std::string& m : exchange.gather(std::move(out))) {
      BlobReader r(m);
      sum += r.get<double>();
      sq += r.get<double>();
    }
    const double mean_d = sum / double(B);
    const float am = float(mean_d), asd = float(std::sqrt(std::max(0.0, sq / double(B) - mean_d * mean_d)));
    std::vector<VectorXf> tr_adv(mine.size()), tr_cadv(mine.size());
    std::vector<safe::TrustRegionBatch> parts;
    for (size_t s = 0; s < mine.size(); ++s) {
      const Batch& b = *mine[s].batch;
      tr_adv[s] = (b.adv.array() - am) / (asd + 1e-8f);
      tr_cadv[s] = cost ? loc[s].cost_adv : VectorXf::Zero(b.size());
    }
    for (size_t s = 0; s < mine.size(); ++s) {
      const Batch& b = *mine[s].batch;
      parts.push_back({.obs = b.obs, .actions = b.actions, .logp_old = b.logp, .adv = tr_adv[s], .cost_adv = tr_cadv[s],
                       .costs = costs});
    }
    const safe::ShardSum shard_sum = [&](const std::vector<Eigen::VectorXd>& v) {
      std::vector<std::vector<double>> vs;
      for (const auto& x : v) vs.emplace_back(x.data(), x.data() + x.size());
      const std::vector<double> t = exchange.sum_doubles(vs);
      return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(t.data(), Index(t.size())));
    };
    st.actor_step = trust_region->step_sharded(ag.actor, ag.log_std, parts, B, shard_sum);
    st.approx_kl = st.actor_step.kl;
  }
  return st;
}

}  // namespace s2c::ppo
