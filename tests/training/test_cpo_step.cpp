#include <gtest/gtest.h>

#include <cmath>

#include "training/safe/cpo/cpo_step.h"

using namespace s2c::cpo;
using Eigen::VectorXd;

namespace {
// The CPO subproblem in 2-D with H = diag(h): max g'd s.t. c + b'd <= 0,
// d'Hd/2 <= delta. Brute force over a fine polar grid of the trust region;
// when nothing is feasible, the point of least b'd (the recovery target).
VectorXd brute_force(const VectorXd& g, const VectorXd& b, double c, double delta, const VectorXd& h,
                     bool& feasible) {
  VectorXd best(2);
  double best_val = -1e300, least_cost = 1e300;
  VectorXd least(2);
  feasible = false;
  const int R = 400, K = 2000;
  for (int i = 1; i <= R; ++i)
    for (int k = 0; k < K; ++k) {
      double rad = std::sqrt(2 * delta) * i / R, a = 2 * M_PI * k / K;
      VectorXd d(2);
      d << rad * std::cos(a) / std::sqrt(h[0]), rad * std::sin(a) / std::sqrt(h[1]);
      double cost = c + b.dot(d);
      if (cost < least_cost) {
        least_cost = cost;
        least = d;
      }
      if (cost <= 0 && g.dot(d) > best_val) {
        best_val = g.dot(d);
        best = d;
        feasible = true;
      }
    }
  return feasible ? best : least;
}

CpoStep solve(const VectorXd& g, const VectorXd& b, double c, double delta, const VectorXd& h) {
  VectorXd x = g.cwiseQuotient(h), p = b.cwiseQuotient(h);
  // Also through conjugate gradient on the diagonal H, to test it.
  auto hv = [&](const VectorXd& v) { return VectorXd(h.cwiseProduct(v)); };
  VectorXd xc = conjugate_gradient(hv, g, 10), pc = conjugate_gradient(hv, b, 10);
  EXPECT_LT((xc - x).norm(), 1e-8);
  EXPECT_LT((pc - p).norm(), 1e-8);
  return cpo_direction(g, b, c, delta, x, p);
}

void expect_matches_brute_force(const VectorXd& g, const VectorXd& b, double c, int want_case) {
  const double delta = 0.01;
  VectorXd h(2);
  h << 2.0, 0.5;
  CpoStep s = solve(g, b, c, delta, h);
  EXPECT_EQ(s.optim_case, want_case);
  bool feasible;
  VectorXd ref = brute_force(g, b, c, delta, h, feasible);
  EXPECT_LT((s.step - ref).norm(), 0.01 * std::sqrt(2 * delta)) << "step " << s.step.transpose()
                                                                   << " ref " << ref.transpose();
  // The step respects the trust region.
  EXPECT_LE(0.5 * s.step.dot(h.cwiseProduct(s.step)), delta * 1.0001);
}
}  // namespace

TEST(CpoStep, Case4NoCostGradientTakesTheTrpoStep) {
  VectorXd g(2), b(2);
  g << 1.0, 0.3;
  b << 0.0, 0.0;
  expect_matches_brute_force(g, b, -0.5, 4);
}

TEST(CpoStep, Case3WholeTrustRegionFeasible) {
  VectorXd g(2), b(2);
  g << 1.0, 0.3;
  b << 0.2, -0.4;
  expect_matches_brute_force(g, b, -5.0, 3);
}

TEST(CpoStep, Case2FeasibleButTheConstraintCutsTheRegion) {
  VectorXd g(2), b(2);
  g << 1.0, 0.3;
  b << 1.0, 0.5;  // the cost rises along the reward direction
  expect_matches_brute_force(g, b, -0.02, 2);
}

TEST(CpoStep, Case1InfeasibleButRecoverableInOneStep) {
  VectorXd g(2), b(2);
  g << 1.0, 0.3;
  b << -0.4, 1.0;
  expect_matches_brute_force(g, b, 0.03, 1);
}

TEST(CpoStep, Case0InfeasibleTakesTheRecoveryStep) {
  VectorXd g(2), b(2);
  g << 1.0, 0.3;
  b << -0.4, 1.0;
  expect_matches_brute_force(g, b, 5.0, 0);
}
