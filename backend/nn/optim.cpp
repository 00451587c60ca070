#include "backend/nn/optim.h"

#include <cmath>
#include <stdexcept>

namespace s2c::nn {

Adam::Adam(Eigen::Index n, const AdamConfig& config)
    : config_(config), m_(Eigen::VectorXf::Zero(n)), v_(Eigen::VectorXf::Zero(n)) {}

Adam Adam::adamw(Eigen::Index n, double lr, double weight_decay, const AdamConfig& rest) {
  AdamConfig c = rest;
  c.lr = lr;
  c.weight_decay = weight_decay;
  return Adam(n, c);
}

void Adam::step(Eigen::Ref<Eigen::VectorXf> params, const Eigen::Ref<const Eigen::VectorXf>& grads) {
  if (params.size() != size() || grads.size() != size())
    throw std::invalid_argument("s2c::nn::Adam::step: parameter/gradient size differs from the optimizer's");
  ++t_;
  const auto b1 = float(config_.beta1), b2 = float(config_.beta2);
  if (config_.weight_decay != 0.0) params *= float(1.0 - config_.lr * config_.weight_decay);
  m_ = b1 * m_ + (1.0f - b1) * grads;
  v_.array() = b2 * v_.array() + (1.0f - b2) * grads.array().square();
  const double bc1 = 1.0 - std::pow(config_.beta1, double(t_));
  const double bc2 = 1.0 - std::pow(config_.beta2, double(t_));
  const auto step_size = float(config_.lr / bc1);
  const auto inv_sqrt_bc2 = float(1.0 / std::sqrt(bc2));
  const auto eps = float(config_.eps);
  params.array() -= step_size * m_.array() / (v_.array().sqrt() * inv_sqrt_bc2 + eps);
}

void Adam::set_state(const Eigen::VectorXf& m, const Eigen::VectorXf& v, int64_t steps) {
  if (m.size() != size() || v.size() != size() || steps < 0)
    throw std::invalid_argument("s2c::nn::Adam::set_state: sizes differ from the optimizer's");
  m_ = m;
  v_ = v;
  t_ = steps;
}

void Adam::reset() {
  m_.setZero();
  v_.setZero();
  t_ = 0;
}

float clip_grad_norm(Eigen::Ref<Eigen::VectorXf> g, float max_norm) {
  const double norm = std::sqrt(g.cast<double>().squaredNorm());
  if (!std::isfinite(norm)) return float(norm);
  if (norm > double(max_norm)) g *= float(double(max_norm) / (norm + 1e-6));
  return float(norm);
}

}  // namespace s2c::nn
