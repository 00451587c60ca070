#include "backend/nn/normalizer.h"

#include <cmath>
#include <stdexcept>

namespace s2c::nn {

RunningNormalizer::RunningNormalizer(int dim, double clip, double eps)
    : clip_(clip), eps_(eps), mean_(Eigen::VectorXd::Zero(dim)), var_(Eigen::VectorXd::Ones(dim)) {
  if (dim < 0 || !(clip > 0) || !(eps >= 0))
    throw std::invalid_argument("s2c::nn::RunningNormalizer: dim >= 0, clip > 0, eps >= 0");
  refresh();
}

void RunningNormalizer::update(const Eigen::Ref<const Eigen::MatrixXf>& batch) {
  if (batch.rows() != dim()) throw std::invalid_argument("s2c::nn::RunningNormalizer::update: batch rows != dim");
  if (frozen_ || batch.cols() == 0) return;
  const Eigen::MatrixXd x = batch.cast<double>();
  const double nb = double(x.cols());
  const Eigen::VectorXd mb = x.rowwise().sum() / nb;
  const Eigen::VectorXd vb = (x.colwise() - mb).array().square().rowwise().sum() / nb;
  merge(nb, mb, vb);
}

void RunningNormalizer::merge(double nb, const Eigen::VectorXd& mb, const Eigen::VectorXd& vb) {
  if (mb.size() != dim() || vb.size() != dim() || !(nb >= 0))
    throw std::invalid_argument("s2c::nn::RunningNormalizer::merge: sizes or count");
  if (frozen_ || nb == 0) return;
  const double n = count_, tot = n + nb;
  const Eigen::VectorXd delta = mb - mean_;
  const Eigen::VectorXd m2 = var_ * n + vb * nb + delta.array().square().matrix() * (n * nb / tot);
  mean_ += delta * (nb / tot);
  var_ = m2 / tot;
  count_ = tot;
  refresh();
}

void RunningNormalizer::normalize(Eigen::Ref<Eigen::MatrixXf> x) const {
  if (x.rows() != dim()) throw std::invalid_argument("s2c::nn::RunningNormalizer::normalize: rows != dim");
  const auto c = float(clip_);
  x.array() = ((x.array().colwise() - mean_f_.array()).colwise() * inv_std_f_.array()).max(-c).min(c);
}

void RunningNormalizer::normalize(const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> out) const {
  if (x.rows() != dim() || out.rows() != dim() || out.cols() != x.cols())
    throw std::invalid_argument("s2c::nn::RunningNormalizer::normalize: shapes");
  const auto c = float(clip_);
  out.array() = ((x.array().colwise() - mean_f_.array()).colwise() * inv_std_f_.array()).max(-c).min(c);
}

void RunningNormalizer::set_state(double count, const Eigen::VectorXd& mean, const Eigen::VectorXd& var) {
  if (mean.size() != dim() || var.size() != dim() || !(count >= 0) || !(var.array() >= 0).all() ||
      !mean.allFinite() || !var.allFinite())
    throw std::invalid_argument("s2c::nn::RunningNormalizer::set_state: sizes, count or variance");
  count_ = count;
  mean_ = mean;
  var_ = var;
  refresh();
}

void RunningNormalizer::refresh() {
  mean_f_ = mean_.cast<float>();
  inv_std_f_ = (var_.array() + eps_).rsqrt().cast<float>().matrix();
}

}  // namespace s2c::nn
