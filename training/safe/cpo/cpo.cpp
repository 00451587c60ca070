#include "training/safe/cpo/cpo.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "backend/nn/distributions.h"
#include "backend/nn/fisher.h"
#include "training/safe/cpo/cpo_step.h"

namespace s2c::safe {
namespace {

using Eigen::MatrixXf;
using Eigen::VectorXd;
using Eigen::VectorXf;

class CpoMethod final : public SafeMethod, public TrustRegionStep {
 public:
  explicit CpoMethod(const CpoConfig& c) : c_(c) {}
  std::string name() const override { return "cpo"; }
  sim::EnvOptions env_options() const override {
    return {.absorbing_violations = false, .end_on_touchdown = true};
  }
  bool uses_cost_critic() const override { return true; }
  TrustRegionStep* trust_region() override { return this; }
  std::vector<std::pair<std::string, double>> metrics() const override {
    return {{"cpo_case", double(last_case_)}, {"cpo_backtracks", double(last_backtracks_)}};
  }

  ActorStepStats step(nn::Mlp& net, VectorXf& log_std, const TrustRegionBatch& in) override {
    const Eigen::Index B = in.obs.cols();
    const int A = int(log_std.size());
    const Eigen::Index P = net.num_params();
    if (B == 0) return {};

    nn::Mlp::Workspace ws;
    const MatrixXf mean_old = net.forward(in.obs, ws);
    const VectorXf log_std_old = log_std;
    // Gradients of the surrogates mean(ratio * adv) at the old policy.
    auto surrogate_grad = [&](const VectorXf& adv) {
      MatrixXf dmean = MatrixXf::Zero(A, B);
      VectorXf dls = VectorXf::Zero(A);
      Eigen::RowVectorXf w = adv.transpose() / float(B);
      nn::DiagGaussian::log_prob_backward(mean_old, log_std_old, in.actions, w, dmean, dls);
      VectorXf grad = VectorXf::Zero(P);
      net.backward_into(ws, dmean, grad.data());
      VectorXd out(P + A);
      out.head(P) = grad.cast<double>();
      out.tail(A) = dls.cast<double>();
      return out;
    };
    const VectorXd g = surrogate_grad(in.adv);
    const VectorXd b = surrogate_grad(in.cost_adv);
    auto hv = [&](const VectorXd& v) {
      VectorXf vf = v.cast<float>(), out(P + A);
      nn::gaussian_fisher_vector_product(net, ws, log_std_old, vf, out, float(c_.damping));
      return VectorXd(out.cast<double>());
    };
    const Eigen::RowVectorXf logp_old = in.logp_old.transpose();
    nn::Mlp::Workspace ws2;
    // The surrogates and the KL at the old policy, or at the net's present parameters.
    auto surrogates = [&](bool at_old, double& reward_surr, double& cost_surr, double& kl) {
      const MatrixXf& mean = at_old ? mean_old : net.forward(in.obs, ws2);
      const VectorXf& ls = at_old ? log_std_old : log_std;
      Eigen::RowVectorXf logp = nn::DiagGaussian::log_prob(mean, ls, in.actions);
      Eigen::RowVectorXf ratio = (logp - logp_old).array().exp();
      reward_surr = double((ratio.array() * in.adv.transpose().array()).mean());
      cost_surr = double((ratio.array() * in.cost_adv.transpose().array()).mean());
      kl = double(nn::DiagGaussian::kl(mean_old, log_std_old, mean, ls).mean());
    };
    return search(net, log_std, in.costs, g, b, hv, surrogates);
  }

  ActorStepStats step_sharded(nn::Mlp& net, VectorXf& log_std, const std::vector<TrustRegionBatch>& mine,
                              Eigen::Index total, const ShardSum& sum) override {
    const int A = int(log_std.size());
    const Eigen::Index P = net.num_params();
    if (total == 0 || mine.empty()) return {};
    const size_t S = mine.size();
    std::vector<nn::Mlp::Workspace> ws(S);
    std::vector<MatrixXf> mean_old(S);
    for (size_t k = 0; k < S; ++k)
      if (mine[k].obs.cols() > 0) mean_old[k] = net.forward(mine[k].obs, ws[k]);
    const VectorXf log_std_old = log_std;
    const double Bt = double(total);
    // Each shard's part of both surrogates' gradients (weights adv / total),
    // summed over the shards: [g; b].
    std::vector<VectorXd> part(S);
    for (size_t k = 0; k < S; ++k) {
      part[k] = VectorXd::Zero(2 * (P + A));
      const Eigen::Index n = mine[k].obs.cols();
      if (n == 0) continue;
      for (int which = 0; which < 2; ++which) {
        const VectorXf& adv = which == 0 ? mine[k].adv : mine[k].cost_adv;
        MatrixXf dmean = MatrixXf::Zero(A, n);
        VectorXf dls = VectorXf::Zero(A);
        Eigen::RowVectorXf w = (adv.cast<double>() / Bt).cast<float>().transpose();
        nn::DiagGaussian::log_prob_backward(mean_old[k], log_std_old, mine[k].actions, w, dmean, dls);
        VectorXf grad = VectorXf::Zero(P);
        net.backward_into(ws[k], dmean, grad.data());
        part[k].segment(which * (P + A), P) = grad.cast<double>();
        part[k].segment(which * (P + A) + P, A) = dls.cast<double>();
      }
    }
    const VectorXd gb = sum(part);
    const VectorXd g = gb.head(P + A), b = gb.tail(P + A);
    // F v + damping v of the whole batch: each shard's (its own mean) weighted
    // by its share of the samples.
    auto hv = [&](const VectorXd& v) {
      std::vector<VectorXd> parts(S);
      const VectorXf vf = v.cast<float>();
      VectorXf out(P + A);
      for (size_t k = 0; k < S; ++k) {
        const Eigen::Index n = mine[k].obs.cols();
        if (n == 0) {
          parts[k] = VectorXd::Zero(P + A);
          continue;
        }
        nn::gaussian_fisher_vector_product(net, ws[k], log_std_old, vf, out, float(c_.damping));
        parts[k] = out.cast<double>() * (double(n) / Bt);
      }
      return sum(parts);
    };
    std::vector<nn::Mlp::Workspace> ws2(S);
    auto surrogates = [&](bool at_old, double& reward_surr, double& cost_surr, double& kl) {
      std::vector<VectorXd> parts(S);
      for (size_t k = 0; k < S; ++k) {
        parts[k] = VectorXd::Zero(3);
        if (mine[k].obs.cols() == 0) continue;
        const MatrixXf& mean = at_old ? mean_old[k] : net.forward(mine[k].obs, ws2[k]);
        const VectorXf& ls = at_old ? log_std_old : log_std;
        Eigen::RowVectorXf logp = nn::DiagGaussian::log_prob(mean, ls, mine[k].actions);
        Eigen::RowVectorXf ratio = (logp - mine[k].logp_old.transpose()).array().exp();
        parts[k][0] = (ratio.array().cast<double>() * mine[k].adv.transpose().array().cast<double>()).sum();
        parts[k][1] = (ratio.array().cast<double>() * mine[k].cost_adv.transpose().array().cast<double>()).sum();
        parts[k][2] = nn::DiagGaussian::kl(mean_old[k], log_std_old, mean, ls).cast<double>().sum();
      }
      const VectorXd t = sum(parts);
      reward_surr = t[0] / Bt;
      cost_surr = t[1] / Bt;
      kl = t[2] / Bt;
    };
    return search(net, log_std, mine.front().costs, g, b, hv, surrogates);
  }

 private:
  // From the surrogates' gradients g, b, the Fisher product hv and the
  // surrogates at the old or the present parameters: the direction, then the
  // backtracking line search (the parameters restored when it finds nothing).
  template <class Hv, class Surrogates>
  ActorStepStats search(nn::Mlp& net, VectorXf& log_std, const IterationCosts& costs, const VectorXd& g,
                        const VectorXd& b, const Hv& hv, const Surrogates& surrogates) {
    const Eigen::Index P = net.num_params();
    const int A = int(log_std.size());
    ActorStepStats st;
    const VectorXd x = cpo::conjugate_gradient(hv, g, c_.cg_iters);
    const VectorXd p = cpo::conjugate_gradient(hv, b, c_.cg_iters);
    const double c = (costs.episode_cost - c_.budget) / std::max(1.0, costs.mean_episode_length);
    cpo::CpoStep dir = cpo::cpo_direction(g, b, c, c_.target_kl, x, p);
    st.optim_case = dir.optim_case;

    // Line search.
    const VectorXf theta_old = net.params();
    const VectorXf log_std_old = log_std;
    double reward_surr0, cost_surr0, kl0;
    surrogates(true, reward_surr0, cost_surr0, kl0);
    double frac = 1.0;
    for (int j = 0; j < c_.backtrack_iters; ++j, frac *= c_.backtrack) {
      net.params() = theta_old + (frac * dir.step.head(P)).cast<float>();
      log_std = log_std_old + (frac * dir.step.tail(A)).cast<float>();
      double reward_surr1, cost_surr1, kl1;
      surrogates(false, reward_surr1, cost_surr1, kl1);
      const bool ok = cpo::line_search_accepts(dir.optim_case, kl1, c_.target_kl, reward_surr0, reward_surr1,
                                               cost_surr0, cost_surr1, c);
      st.backtracks = j;
      st.kl = kl1;
      if (ok) {
        st.accepted = true;
        break;
      }
    }
    if (!st.accepted) {
      net.params() = theta_old;
      log_std = log_std_old;
      st.kl = 0;
    }
    last_case_ = st.optim_case;
    last_backtracks_ = st.accepted ? st.backtracks : -1;
    return st;
  }

  CpoConfig c_;
  int last_case_ = -1, last_backtracks_ = 0;
};

}  // namespace

std::unique_ptr<SafeMethod> make_cpo_method(const CpoConfig& c) {
  return std::make_unique<CpoMethod>(c);
}

}  // namespace s2c::safe
