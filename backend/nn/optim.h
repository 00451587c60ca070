// Optimizers on flat parameter vectors: Adam / AdamW, and gradient-norm clipping.
//
// Adam (Kingma & Ba; the update of torch.optim.Adam, eps outside the square root):
//   t ← t + 1;  m ← β₁m + (1−β₁)g;  v ← β₂v + (1−β₂)g²
//   θ ← θ − (lr / (1−β₁ᵗ)) · m / (√v / √(1−β₂ᵗ) + eps)
// AdamW (Loshchilov & Hutter, torch.optim.AdamW) first decays the weights,
// decoupled from the gradient: θ ← θ (1 − lr·weight_decay).
// The learning rate can change every step (set_lr, for linear annealing).
#pragma once

#include <cstdint>

#include "backend/nn/eigen.h"

namespace s2c::nn {

struct AdamConfig {
  double lr = 3e-4;           // learning rate (settable each step)
  double beta1 = 0.9;         // first-moment decay
  double beta2 = 0.999;       // second-moment decay
  double eps = 1e-8;          // added to √v̂ (PPO uses 1e-5)
  double weight_decay = 0.0;  // decoupled (AdamW) decay per unit lr; 0 = plain Adam
};

class Adam {
 public:
  Adam() = default;
  // Optimizer for `n` parameters; state zero.
  explicit Adam(Eigen::Index n, const AdamConfig& config = {});
  // AdamW: Adam with decoupled weight decay.
  static Adam adamw(Eigen::Index n, double lr, double weight_decay, const AdamConfig& rest = {});

  // One update of params from grads (both of size()).
  void step(Eigen::Ref<Eigen::VectorXf> params, const Eigen::Ref<const Eigen::VectorXf>& grads);

  void set_lr(double lr) { config_.lr = lr; }
  double lr() const { return config_.lr; }
  const AdamConfig& config() const { return config_; }
  AdamConfig& config() { return config_; }
  Eigen::Index size() const { return m_.size(); }

  // State, for checkpoints: first and second moments and the step count t.
  const Eigen::VectorXf& m() const { return m_; }
  const Eigen::VectorXf& v() const { return v_; }
  int64_t steps() const { return t_; }
  // Replaces the state; throws std::invalid_argument when sizes differ from size().
  void set_state(const Eigen::VectorXf& m, const Eigen::VectorXf& v, int64_t steps);
  // Zero moments, t = 0.
  void reset();

 private:
  AdamConfig config_;
  Eigen::VectorXf m_, v_;
  int64_t t_ = 0;
};

// Scales g in place so that ‖g‖₂ ≤ max_norm, as torch.nn.utils.clip_grad_norm_
// (factor max_norm / (‖g‖ + 1e-6) when ‖g‖ > max_norm). Returns ‖g‖ before
// clipping (computed in double). A non-finite norm is returned with g unchanged.
float clip_grad_norm(Eigen::Ref<Eigen::VectorXf> g, float max_norm);

}  // namespace s2c::nn
