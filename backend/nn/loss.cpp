#include "backend/nn/loss.h"

#include <cmath>
#include <stdexcept>

namespace s2c::nn {

namespace {
template <class T>
void check(const Eigen::Ref<const MatrixT<T>>& p, const Eigen::Ref<const MatrixT<T>>& t) {
  if (p.rows() != t.rows() || p.cols() != t.cols() || p.size() == 0)
    throw std::invalid_argument("s2c::nn loss: prediction and target must have the same non-empty shape");
}
}  // namespace

template <class T>
T mse_loss(const Eigen::Ref<const MatrixT<T>>& pred, const Eigen::Ref<const MatrixT<T>>& target, MatrixT<T>* grad) {
  check<T>(pred, target);
  const double n = double(pred.size());
  const double sum = (pred - target).template cast<double>().squaredNorm();
  if (grad) *grad = (pred - target) * T(2.0 / n);
  return T(sum / n);
}

template <class T>
T huber_loss(const Eigen::Ref<const MatrixT<T>>& pred, const Eigen::Ref<const MatrixT<T>>& target, T delta,
             MatrixT<T>* grad) {
  check<T>(pred, target);
  if (!(delta > T(0))) throw std::invalid_argument("s2c::nn::huber_loss: delta must be > 0");
  const double n = double(pred.size());
  const double d = double(delta);
  double sum = 0;
  for (Eigen::Index j = 0; j < pred.cols(); ++j)
    for (Eigen::Index i = 0; i < pred.rows(); ++i) {
      const double x = double(pred(i, j)) - double(target(i, j));
      const double ax = std::abs(x);
      sum += ax <= d ? 0.5 * x * x : d * (ax - 0.5 * d);
    }
  if (grad) *grad = ((pred - target).array().max(-delta).min(delta) * T(1.0 / n)).matrix();
  return T(sum / n);
}

template float mse_loss<float>(const Eigen::Ref<const MatrixT<float>>&, const Eigen::Ref<const MatrixT<float>>&,
                               MatrixT<float>*);
template double mse_loss<double>(const Eigen::Ref<const MatrixT<double>>&, const Eigen::Ref<const MatrixT<double>>&,
                                 MatrixT<double>*);
template float huber_loss<float>(const Eigen::Ref<const MatrixT<float>>&, const Eigen::Ref<const MatrixT<float>>&,
                                 float, MatrixT<float>*);
template double huber_loss<double>(const Eigen::Ref<const MatrixT<double>>&,
                                   const Eigen::Ref<const MatrixT<double>>&, double, MatrixT<double>*);

}  // namespace s2c::nn
