#include "training/ppo/update.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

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

// Clipped value loss 0.5 max((v - R)^2, (v_clip - R)^2) (or plain 0.5 (v - R)^2);
// writes dL/dv (1 x n) scaled by `scale`; returns the mean loss.
double value_loss(const RowVectorXf& v, const VectorXf& v_old, const VectorXf& ret, double clip,
                  bool clipped, double scale, MatrixXf& dv) {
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
    dv(0, j) = float(scale * g / n);
  }
  return loss / n;
}

}  // namespace

UpdateStats ppo_update(Agent& ag, const Batch& b, const PpoConfig& c, double lr,
                       safe::SafeMethod& method, const safe::IterationCosts& costs, Rng& rng) {
  UpdateStats st;
  const Index B = b.size();
  if (B == 0) return st;
  for (nn::Adam* o : {&ag.actor_opt, &ag.log_std_opt, &ag.critic_opt, &ag.cost_opt}) o->set_lr(lr);
  const bool cost = method.uses_cost_critic() && ag.has_cost_critic;
  const bool ppo_actor = !method.own_actor_step();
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
          double lr_ = double(logp[j]) - logp_old[j];
          double ratio = std::exp(lr_);
          double a = adv[j];
          double s1 = ratio * a, s2 = std::clamp(ratio, 1 - c.clip, 1 + c.clip) * a;
          pl += -std::min(s1, s2);
          // d(-min)/dlogp = -ratio * a where the unclipped term is active.
          w[j] = (s1 <= s2) ? float(-ratio * a / mb) : 0.f;
          kl += (ratio - 1) - lr_;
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
      double n2 = g_actor.squaredNorm() + g_ls.squaredNorm() + g_critic.squaredNorm();
      double norm = std::sqrt(n2);
      st.grad_norm += norm;
      if (c.max_grad_norm > 0 && norm > c.max_grad_norm) {
        float s = float(c.max_grad_norm / (norm + 1e-6));
        g_actor *= s;
        g_ls *= s;
        g_critic *= s;
      }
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
    safe::ActorBatch ab{&ag.actor, &ag.log_std, &b.obs, &b.actions, &b.logp, &a, &ca, costs};
    st.actor_step = method.actor_step(ab);
    st.approx_kl = st.actor_step.kl;
  }
  return st;
}

}  // namespace s2c::ppo
