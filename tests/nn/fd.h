// Finite-difference helpers for the nn tests (double precision, central differences).
#pragma once

#include <gtest/gtest.h>

#include <functional>

#include "backend/base/rng.h"
#include "backend/nn/eigen.h"

namespace s2c::nn::test {

// Central-difference gradient of f at x with step h.
inline Eigen::VectorXd fd_gradient(const std::function<double(const Eigen::VectorXd&)>& f, Eigen::VectorXd x,
                                   double h = 1e-6) {
  Eigen::VectorXd g(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double x0 = x(i);
    x(i) = x0 + h;
    const double fp = f(x);
    x(i) = x0 - h;
    const double fm = f(x);
    x(i) = x0;
    g(i) = (fp - fm) / (2 * h);
  }
  return g;
}

// max |a − b| / (|a| + |b| + floor), element-wise: a relative error that does
// not blow up where both are ~0.
inline double rel_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double floor = 1e-3) {
  EXPECT_EQ(a.rows(), b.rows());
  EXPECT_EQ(a.cols(), b.cols());
  double worst = 0;
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      worst = std::max(worst, std::abs(a(i, j) - b(i, j)) / (std::abs(a(i, j)) + std::abs(b(i, j)) + floor));
  return worst;
}

inline Eigen::MatrixXd random_matrix(Eigen::Index r, Eigen::Index c, uint64_t seed, double scale = 1.0) {
  s2c::Rng rng(seed);
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) m(i, j) = scale * rng.normal();
  return m;
}

}  // namespace s2c::nn::test
