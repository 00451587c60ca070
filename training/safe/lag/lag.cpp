#include "training/safe/lag/lag.h"

#include <algorithm>

namespace s2c::safe {

double lagrange_update(double lambda, double episode_cost, const LagConfig& c) {
  return std::clamp(lambda + c.lr * (episode_cost - c.budget), 0.0, c.max);
}

namespace {
class LagMethod final : public SafeMethod {
 public:
  explicit LagMethod(const LagConfig& c) : c_(c), lambda_(c.init) {}
  std::string name() const override { return "lag"; }
  sim::EnvOptions env_options() const override {
    return {.absorbing_violations = false, .end_on_touchdown = true};
  }
  bool uses_cost_critic() const override { return true; }
  void before_update(const IterationCosts& costs) override {
    if (costs.episodes > 0) lambda_ = lagrange_update(lambda_, costs.episode_cost, c_);
  }
  void combine(Eigen::VectorXf& adv, const Eigen::VectorXf& cost_adv) const override {
    adv = (adv - float(lambda_) * cost_adv) / float(1.0 + lambda_);
  }
  std::vector<std::pair<std::string, double>> metrics() const override {
    return {{"lambda", lambda_}};
  }
  void save(nn::Checkpoint& ck, const std::string& p) const override {
    double l = lambda_;
    ck.put_f64(p + "/lambda", std::span<const double>(&l, 1));
  }
  void load(const nn::Checkpoint& ck, const std::string& p) override {
    lambda_ = ck.f64(p + "/lambda").at(0);
  }

 private:
  LagConfig c_;
  double lambda_;
};
}  // namespace

std::unique_ptr<SafeMethod> make_lag_method(const LagConfig& c) {
  return std::make_unique<LagMethod>(c);
}

}  // namespace s2c::safe
