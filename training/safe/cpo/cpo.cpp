#include "training/safe/cpo/cpo.h"

#include <cmath>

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
    ActorStepStats st;
    if (B == 0) return st;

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
    const VectorXd x = cpo::conjugate_gradient(hv, g, c_.cg_iters);
    const VectorXd p = cpo::conjugate_gradient(hv, b, c_.cg_iters);
    const double c = (in.costs.episode_cost - c_.budget) / std::max(1.0, in.costs.mean_episode_length);
    cpo::CpoStep dir = cpo::cpo_direction(g, b, c, c_.target_kl, x, p);
    st.optim_case = dir.optim_case;

    // Line search.
    const VectorXf theta_old = net.params();
    const Eigen::RowVectorXf logp_old = in.logp_old.transpose();
    auto surrogates = [&](const MatrixXf& mean, const VectorXf& ls, double& reward_surr, double& cost_surr,
                          double& kl) {
      Eigen::RowVectorXf logp = nn::DiagGaussian::log_prob(mean, ls, in.actions);
      Eigen::RowVectorXf ratio = (logp - logp_old).array().exp();
      reward_surr = double((ratio.array() * in.adv.transpose().array()).mean());
      cost_surr = double((ratio.array() * in.cost_adv.transpose().array()).mean());
      kl = double(nn::DiagGaussian::kl(mean_old, log_std_old, mean, ls).mean());
    };
    double reward_surr0, cost_surr0, kl0;
    surrogates(mean_old, log_std_old, reward_surr0, cost_surr0, kl0);
    nn::Mlp::Workspace ws2;
    double frac = 1.0;
    for (int j = 0; j < c_.backtrack_iters; ++j, frac *= c_.backtrack) {
      net.params() = theta_old + (frac * dir.step.head(P)).cast<float>();
      log_std = log_std_old + (frac * dir.step.tail(A)).cast<float>();
      const MatrixXf& mean = net.forward(in.obs, ws2);
      double reward_surr1, cost_surr1, kl1;
      surrogates(mean, log_std, reward_surr1, cost_surr1, kl1);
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

 private:
  CpoConfig c_;
  int last_case_ = -1, last_backtracks_ = 0;
};

}  // namespace

std::unique_ptr<SafeMethod> make_cpo_method(const CpoConfig& c) {
  return std::make_unique<CpoMethod>(c);
}

}  // namespace s2c::safe
