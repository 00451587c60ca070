#include "training/safe/cpo/cpo_step.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace s2c::cpo {

CpoStep cpo_direction(const Eigen::VectorXd& g, const Eigen::VectorXd& b, double c, double delta,
                      const Eigen::VectorXd& x, const Eigen::VectorXd& p) {
  CpoStep out;
  const double eps = 1e-8;
  const double q = g.dot(x);
  // The reference formulas take g as the gradient of the loss (the negative
  // reward surrogate): in that convention r = -g'H^-1 b. With our ascent g the
  // step keeps its form (x - nu p) / lambda.
  const double r = -g.dot(p);
  const double s = b.dot(p);
  if (b.dot(b) <= eps && c < 0) {
    out.optim_case = 4;
    out.step = std::sqrt(2 * delta / (q + eps)) * x;
    return out;
  }
  const double A = q - r * r / s;
  const double B = 2 * delta - c * c / s;
  if (c < 0 && B < 0) {
    out.optim_case = 3;
    out.step = std::sqrt(2 * delta / (q + eps)) * x;
    return out;
  }
  if (c >= 0 && B < 0) {
    out.optim_case = 0;
    out.step = -std::sqrt(2 * delta / (s + eps)) * p;
    return out;
  }
  out.optim_case = c < 0 ? 2 : 1;
  const double inf = std::numeric_limits<double>::infinity();
  double lam_a = std::sqrt(std::max(A, 0.0) / (B + eps));
  double lam_b = std::sqrt(q / (2 * delta));
  double lo_a, hi_a, lo_b, hi_b;
  if (c < 0) {
    lo_a = 0;
    hi_a = r / c;
    lo_b = r / c;
    hi_b = inf;
  } else {
    lo_a = r / c;
    hi_a = inf;
    lo_b = 0;
    hi_b = r / c;
  }
  auto project = [](double v, double lo, double hi) {
    if (lo > hi) std::swap(lo, hi);
    return std::clamp(v, std::max(lo, 0.0), std::max(hi, 0.0));
  };
  lam_a = project(lam_a, lo_a, hi_a);
  lam_b = project(lam_b, lo_b, hi_b);
  auto f_a = [&](double l) { return -0.5 * (A / (l + eps) + B * l) - r * c / (s + eps); };
  auto f_b = [&](double l) { return -0.5 * (q / (l + eps) + 2 * delta * l); };
  double lam = f_a(lam_a) >= f_b(lam_b) ? lam_a : lam_b;
  double nu = std::max(0.0, lam * c - r) / (s + eps);
  out.lambda = lam;
  out.nu = nu;
  out.step = (1.0 / (lam + eps)) * (x - nu * p);
  return out;
}

bool line_search_accepts(int optim_case, double kl, double target_kl, double reward0, double reward1,
                         double cost0, double cost1, double c) {
  return kl <= target_kl && std::isfinite(reward1) && (optim_case <= 1 || reward1 >= reward0) &&
         (cost1 - cost0) <= std::max(0.0, -c);
}

}  // namespace s2c::cpo
