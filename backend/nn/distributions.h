// Action distributions for policy-gradient and soft actor-critic training.
//
// Batches are d × B (one sample per column), like the networks' outputs.
// Backward functions take the upstream gradient and ADD into their outputs
// (the caller zeroes them), so several loss terms can share one buffer.
//
// DiagGaussian: N(μ, diag σ²), σ = exp(log_std), log_std one learned vector
// shared by every sample (state-independent, PPO / CPO / PPO-Lagrangian):
//   log p(a)   = Σᵢ −½ zᵢ² − log σᵢ − ½ log 2π,   zᵢ = (aᵢ − μᵢ)/σᵢ
//     ∂/∂μᵢ = zᵢ/σᵢ,   ∂/∂log σᵢ = zᵢ² − 1
//   H          = Σᵢ ½ + ½ log 2π + log σᵢ,        ∂H/∂log σᵢ = 1
//   KL(o ‖ n)  = Σᵢ log σₙᵢ − log σₒᵢ + (σₒᵢ² + (μₒᵢ − μₙᵢ)²)/(2σₙᵢ²) − ½
//     ∂/∂μₙᵢ = (μₙᵢ − μₒᵢ)/σₙᵢ²,   ∂/∂log σₙᵢ = 1 − (σₒᵢ² + (μₒᵢ − μₙᵢ)²)/σₙᵢ²
//
// TanhGaussian (SAC): the actor outputs μ and log σ per sample; log σ is
// clamped to [log_std_min, log_std_max] (default [−20, 2]). With ε ~ N(0, I):
//   u = μ + σ ε,  a = tanh u
//   log π(a) = Σᵢ −½ εᵢ² − log σᵢ − ½ log 2π − log(1 − tanh² uᵢ)
//   log(1 − tanh² u) = 2 (log 2 − u − softplus(−2u))      (stable for large |u|)
// Reparameterized gradients (ε held fixed), with s = 1 − aᵢ² = exp(that log):
//   ∂aᵢ/∂μᵢ = s,  ∂aᵢ/∂log σᵢ = s σᵢ εᵢ,
//   ∂log π/∂μᵢ = 2aᵢ,  ∂log π/∂log σᵢ = −1 + 2aᵢ σᵢ εᵢ
// Where the raw log σ lies outside the clamp range its gradient is zero.
#pragma once

#include "backend/base/rng.h"
#include "backend/nn/eigen.h"

namespace s2c::nn {

template <class T>
struct DiagGaussianT {
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  using RowVector = Eigen::Matrix<T, 1, Eigen::Dynamic>;
  using MatrixCRef = Eigen::Ref<const Matrix>;
  using VectorCRef = Eigen::Ref<const Vector>;
  using RowVectorCRef = Eigen::Ref<const RowVector>;

  // a = μ + σ ε; ε drawn column by column, row by row from rng. out is resized.
  static void sample(const MatrixCRef& mean, const VectorCRef& log_std, Rng& rng, Matrix& out);
  // log p(a) per sample (1 × B).
  static RowVector log_prob(const MatrixCRef& mean, const VectorCRef& log_std, const MatrixCRef& actions);
  // Adds Σ_b w_b ∂log p_b/∂μ to dmean (d × B) and Σ_b w_b ∂log p_b/∂log σ to dlog_std (d).
  static void log_prob_backward(const MatrixCRef& mean, const VectorCRef& log_std, const MatrixCRef& actions,
                                const RowVectorCRef& w, Eigen::Ref<Matrix> dmean, Eigen::Ref<Vector> dlog_std);
  // Entropy of one sample's distribution (the same for every sample).
  static T entropy(const VectorCRef& log_std);
  // Adds w · ∂H/∂log σ (= w per dimension) to dlog_std.
  static void entropy_backward(const VectorCRef& log_std, T w, Eigen::Ref<Vector> dlog_std);
  // KL(old ‖ new) per sample (1 × B).
  static RowVector kl(const MatrixCRef& mean_old, const VectorCRef& log_std_old, const MatrixCRef& mean_new,
                      const VectorCRef& log_std_new);
  // Adds Σ_b w_b ∂KL_b/∂(new μ, new log σ) to dmean_new (d × B) and dlog_std_new (d).
  static void kl_backward(const MatrixCRef& mean_old, const VectorCRef& log_std_old, const MatrixCRef& mean_new,
                          const VectorCRef& log_std_new, const RowVectorCRef& w, Eigen::Ref<Matrix> dmean_new,
                          Eigen::Ref<Vector> dlog_std_new);
};

template <class T>
struct TanhGaussianT {
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  using RowVector = Eigen::Matrix<T, 1, Eigen::Dynamic>;
  using MatrixCRef = Eigen::Ref<const Matrix>;
  using RowVectorCRef = Eigen::Ref<const RowVector>;

  T log_std_min = T(-20);
  T log_std_max = T(2);

  // One reparameterized draw of a batch, kept for backward.
  struct Sample {
    Matrix eps;       // ε
    Matrix log_std;   // clamped log σ
    Matrix action;    // a = tanh(μ + σ ε)
    Matrix log1m_a2;  // log(1 − a²), stable form
    RowVector log_prob;  // log π(a) per sample
  };

  // Draws ε from rng (column by column) and evaluates the sample.
  void sample(const MatrixCRef& mean, const MatrixCRef& log_std_raw, Rng& rng, Sample& out) const;
  // Evaluates a, log π(a) for a given ε (d × B).
  void evaluate(const MatrixCRef& mean, const MatrixCRef& log_std_raw, const MatrixCRef& eps, Sample& out) const;
  // Given dL/da (d × B) and dL/dlog π (1 × B) of a sample s, adds dL/dμ and
  // dL/d(raw log σ) to dmean and dlog_std (d × B each).
  void backward(const MatrixCRef& log_std_raw, const Sample& s, const MatrixCRef& dL_da,
                const RowVectorCRef& dL_dlogp, Eigen::Ref<Matrix> dmean, Eigen::Ref<Matrix> dlog_std) const;
  // The deterministic action tanh(μ) (evaluation / deployment).
  static Matrix mode(const MatrixCRef& mean) { return mean.array().tanh().matrix(); }
};

using DiagGaussian = DiagGaussianT<float>;
using TanhGaussian = TanhGaussianT<float>;

extern template struct DiagGaussianT<float>;
extern template struct DiagGaussianT<double>;
extern template struct TanhGaussianT<float>;
extern template struct TanhGaussianT<double>;

}  // namespace s2c::nn
