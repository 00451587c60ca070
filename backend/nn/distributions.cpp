#include "backend/nn/distributions.h"

#include <cmath>
#include <stdexcept>

namespace s2c::nn {

namespace {
constexpr double kHalfLog2Pi = 0.91893853320467274178;  // ½ log 2π
constexpr double kLog2 = 0.69314718055994530942;

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("s2c::nn distributions: ") + what);
}

template <class M, class V>
void check_mean(const M& mean, const V& log_std) {
  require(mean.rows() == log_std.size(), "mean rows must equal log_std size");
}
}  // namespace

// ---------------------------------------------------------------- DiagGaussian

template <class T>
void DiagGaussianT<T>::sample(const MatrixCRef& mean, const VectorCRef& log_std, Rng& rng, Matrix& out) {
  check_mean(mean, log_std);
  out.resize(mean.rows(), mean.cols());
  const Vector std = log_std.array().exp().matrix();
  for (Eigen::Index b = 0; b < mean.cols(); ++b)
    for (Eigen::Index i = 0; i < mean.rows(); ++i) out(i, b) = mean(i, b) + std(i) * T(rng.normal());
}

template <class T>
typename DiagGaussianT<T>::RowVector DiagGaussianT<T>::log_prob(const MatrixCRef& mean, const VectorCRef& log_std,
                                                               const MatrixCRef& actions) {
  check_mean(mean, log_std);
  require(actions.rows() == mean.rows() && actions.cols() == mean.cols(), "actions shape must equal mean shape");
  const Vector inv_std = (-log_std.array()).exp().matrix();
  const T constant = -log_std.sum() - T(kHalfLog2Pi) * T(mean.rows());
  const Matrix z = ((actions - mean).array().colwise() * inv_std.array()).matrix();
  return (T(-0.5) * z.colwise().squaredNorm().array() + constant).matrix();
}

template <class T>
void DiagGaussianT<T>::log_prob_backward(const MatrixCRef& mean, const VectorCRef& log_std, const MatrixCRef& actions,
                                         const RowVectorCRef& w, Eigen::Ref<Matrix> dmean,
                                         Eigen::Ref<Vector> dlog_std) {
  check_mean(mean, log_std);
  require(actions.rows() == mean.rows() && actions.cols() == mean.cols() && w.size() == mean.cols() &&
              dmean.rows() == mean.rows() && dmean.cols() == mean.cols() && dlog_std.size() == log_std.size(),
          "log_prob_backward shapes");
  const Vector inv_std = (-log_std.array()).exp().matrix();
  const Matrix z = ((actions - mean).array().colwise() * inv_std.array()).matrix();
  // ∂/∂μ = z/σ, ∂/∂log σ = z² − 1, each weighted by w_b.
  dmean.array() += (z.array().colwise() * inv_std.array()).rowwise() * w.array();
  dlog_std += ((z.array().square() - T(1)).rowwise() * w.array()).rowwise().sum().matrix();
}

template <class T>
T DiagGaussianT<T>::entropy(const VectorCRef& log_std) {
  return log_std.sum() + T(0.5 + kHalfLog2Pi) * T(log_std.size());
}

template <class T>
void DiagGaussianT<T>::entropy_backward(const VectorCRef& log_std, T w, Eigen::Ref<Vector> dlog_std) {
  require(dlog_std.size() == log_std.size(), "entropy_backward shapes");
  dlog_std.array() += w;
}

template <class T>
typename DiagGaussianT<T>::RowVector DiagGaussianT<T>::kl(const MatrixCRef& mean_old, const VectorCRef& log_std_old,
                                                         const MatrixCRef& mean_new, const VectorCRef& log_std_new) {
  check_mean(mean_old, log_std_old);
  check_mean(mean_new, log_std_new);
  require(mean_old.cols() == mean_new.cols() && mean_old.rows() == mean_new.rows(), "kl shapes");
  const Vector var_old = (T(2) * log_std_old.array()).exp().matrix();
  const Vector inv_2var_new = (T(0.5) * (T(-2) * log_std_new.array()).exp()).matrix();
  const T constant = (log_std_new - log_std_old).sum() - T(0.5) * T(mean_old.rows());
  const auto diff2 = (mean_old - mean_new).array().square();
  return (((diff2.colwise() + var_old.array()).colwise() * inv_2var_new.array()).colwise().sum() + constant)
      .matrix();
}

template <class T>
void DiagGaussianT<T>::kl_backward(const MatrixCRef& mean_old, const VectorCRef& log_std_old,
                                   const MatrixCRef& mean_new, const VectorCRef& log_std_new, const RowVectorCRef& w,
                                   Eigen::Ref<Matrix> dmean_new, Eigen::Ref<Vector> dlog_std_new) {
  check_mean(mean_old, log_std_old);
  check_mean(mean_new, log_std_new);
  require(mean_old.cols() == mean_new.cols() && mean_old.rows() == mean_new.rows() && w.size() == mean_new.cols() &&
              dmean_new.rows() == mean_new.rows() && dmean_new.cols() == mean_new.cols() &&
              dlog_std_new.size() == log_std_new.size(),
          "kl_backward shapes");
  const Vector var_old = (T(2) * log_std_old.array()).exp().matrix();
  const Vector inv_var_new = (T(-2) * log_std_new.array()).exp().matrix();
  const Matrix diff = mean_new - mean_old;
  dmean_new.array() += (diff.array().colwise() * inv_var_new.array()).rowwise() * w.array();
  const auto ratio = (diff.array().square().colwise() + var_old.array()).colwise() * inv_var_new.array();
  dlog_std_new += ((T(1) - ratio).rowwise() * w.array()).rowwise().sum().matrix();
}

// ---------------------------------------------------------------- TanhGaussian

template <class T>
void TanhGaussianT<T>::sample(const MatrixCRef& mean, const MatrixCRef& log_std_raw, Rng& rng, Sample& out) const {
  Matrix eps(mean.rows(), mean.cols());
  for (Eigen::Index b = 0; b < eps.cols(); ++b)
    for (Eigen::Index i = 0; i < eps.rows(); ++i) eps(i, b) = T(rng.normal());
  evaluate(mean, log_std_raw, eps, out);
}

template <class T>
void TanhGaussianT<T>::evaluate(const MatrixCRef& mean, const MatrixCRef& log_std_raw, const MatrixCRef& eps,
                                Sample& out) const {
  require(log_std_raw.rows() == mean.rows() && log_std_raw.cols() == mean.cols() && eps.rows() == mean.rows() &&
              eps.cols() == mean.cols(),
          "tanh-Gaussian: mean, log_std and eps must have the same shape");
  out.eps = eps;
  out.log_std = log_std_raw.array().max(log_std_min).min(log_std_max).matrix();
  const Matrix u = (mean.array() + out.log_std.array().exp() * eps.array()).matrix();
  out.action = u.array().tanh().matrix();
  // softplus(x) = max(x, 0) + log1p(exp(−|x|)) with x = −2u.
  const auto x = T(-2) * u.array();
  const auto softplus = x.max(T(0)) + (-x.abs()).exp().log1p();
  out.log1m_a2 = (T(2) * (T(kLog2) - u.array() - softplus)).matrix();
  out.log_prob = (T(-0.5) * eps.array().square() - out.log_std.array() - T(kHalfLog2Pi) - out.log1m_a2.array())
                     .colwise()
                     .sum()
                     .matrix();
}

template <class T>
void TanhGaussianT<T>::backward(const MatrixCRef& log_std_raw, const Sample& s, const MatrixCRef& dL_da,
                                const RowVectorCRef& dL_dlogp, Eigen::Ref<Matrix> dmean,
                                Eigen::Ref<Matrix> dlog_std) const {
  const Eigen::Index d = s.action.rows(), B = s.action.cols();
  require(log_std_raw.rows() == d && log_std_raw.cols() == B && dL_da.rows() == d && dL_da.cols() == B &&
              dL_dlogp.size() == B && dmean.rows() == d && dmean.cols() == B && dlog_std.rows() == d &&
              dlog_std.cols() == B,
          "tanh-Gaussian backward shapes");
  // g_u = ∂L/∂u = dL/da · (1 − a²) + dL/dlogπ · 2a
  const Matrix gu = (dL_da.array() * s.log1m_a2.array().exp() +
                     (T(2) * s.action.array()).rowwise() * dL_dlogp.array())
                        .matrix();
  dmean += gu;
  // ∂L/∂log σ = g_u σ ε − dL/dlogπ, zero outside the clamp range.
  const auto inside = (log_std_raw.array() >= log_std_min && log_std_raw.array() <= log_std_max).template cast<T>();
  const Matrix gs = ((gu.array() * s.log_std.array().exp() * s.eps.array()).rowwise() - dL_dlogp.array()).matrix();
  dlog_std.array() += gs.array() * inside;
}

template struct DiagGaussianT<float>;
template struct DiagGaussianT<double>;
template struct TanhGaussianT<float>;
template struct TanhGaussianT<double>;

}  // namespace s2c::nn
