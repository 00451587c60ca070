// Running mean / standard deviation of observations, for input normalization.
//
// Statistics are kept in double. A batch (dim × B) is merged with the parallel
// formula of Chan, Golub & LeVeque (population variance, as gym's RunningMeanStd):
//   δ = μ_b − μ,  n' = n + n_b,  μ' = μ + δ n_b / n',
//   M2' = n var + n_b var_b + δ² n n_b / n',  var' = M2' / n'.
// normalize: y = clip((x − μ) / √(var + eps), −clip, clip). Before any data
// μ = 0, var = 1. A frozen normalizer ignores update() (evaluation, deployment).
#pragma once

#include "backend/nn/eigen.h"

namespace s2c::nn {

class RunningNormalizer {
 public:
  RunningNormalizer() = default;
  explicit RunningNormalizer(int dim, double clip = 10.0, double eps = 1e-8);

  int dim() const { return static_cast<int>(mean_.size()); }
  // Merges the column statistics of batch (dim × B); no-op when frozen or B = 0.
  void update(const Eigen::Ref<const Eigen::MatrixXf>& batch);
  // Merges statistics gathered elsewhere (another worker's normalizer).
  void merge(double count, const Eigen::VectorXd& mean, const Eigen::VectorXd& var);

  // In place, any number of columns (a single observation is a dim × 1 block).
  void normalize(Eigen::Ref<Eigen::MatrixXf> x) const;
  // Out of place; out must have x's shape. No allocation.
  void normalize(const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> out) const;

  void set_frozen(bool frozen) { frozen_ = frozen; }
  bool frozen() const { return frozen_; }
  double count() const { return count_; }
  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::VectorXd& var() const { return var_; }
  double clip() const { return clip_; }
  double eps() const { return eps_; }
  // Replaces the statistics (checkpoint load); throws std::invalid_argument on
  // size mismatch, negative count or negative variance.
  void set_state(double count, const Eigen::VectorXd& mean, const Eigen::VectorXd& var);

 private:
  void refresh();
  double count_ = 0, clip_ = 10.0, eps_ = 1e-8;
  bool frozen_ = false;
  Eigen::VectorXd mean_, var_;
  Eigen::VectorXf mean_f_, inv_std_f_;  // float copies used by normalize
};

}  // namespace s2c::nn
