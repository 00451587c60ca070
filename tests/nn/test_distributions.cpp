// Losses and action distributions: values against direct formulas, gradients
// against finite differences (double), sampling statistics.
#include <gtest/gtest.h>

#include <cmath>

#include "backend/nn/distributions.h"
#include "backend/nn/loss.h"
#include "tests/nn/fd.h"

namespace s2c::nn {
namespace {

using test::fd_gradient;
using test::random_matrix;
using test::rel_error;
using G = DiagGaussianT<double>;
using TG = TanhGaussianT<double>;

Eigen::VectorXd flat(const Eigen::MatrixXd& m) { return Eigen::Map<const Eigen::VectorXd>(m.data(), m.size()); }
Eigen::MatrixXd shaped(const Eigen::VectorXd& v, Eigen::Index r, Eigen::Index c) {
  return Eigen::Map<const Eigen::MatrixXd>(v.data(), r, c);
}

// ---------------------------------------------------------------- losses

TEST(Loss, MseValueAndGradient) {
  const Eigen::MatrixXd p = random_matrix(3, 5, 1), t = random_matrix(3, 5, 2);
  Eigen::MatrixXd g;
  const double l = mse_loss<double>(p, t, &g);
  EXPECT_NEAR(l, (p - t).squaredNorm() / 15.0, 1e-14);
  const Eigen::VectorXd fd =
      fd_gradient([&](const Eigen::VectorXd& x) { return mse_loss<double>(shaped(x, 3, 5), t); }, flat(p));
  EXPECT_LT(rel_error(flat(g), fd), 1e-6);
  EXPECT_NEAR(mse_loss<float>(p.cast<float>(), t.cast<float>()), l, 1e-5);
}

TEST(Loss, HuberValueAndGradientBothSidesOfDelta) {
  Eigen::MatrixXd p(1, 6), t = Eigen::MatrixXd::Zero(1, 6);
  p << -3.0, -0.7, -0.1, 0.2, 0.9, 4.0;  // |x| below and above delta = 1
  Eigen::MatrixXd g;
  const double l = huber_loss<double>(p, t, 1.0, &g);
  double want = 0;
  for (int i = 0; i < 6; ++i) {
    const double a = std::abs(p(0, i));
    want += a <= 1 ? 0.5 * a * a : a - 0.5;
  }
  EXPECT_NEAR(l, want / 6, 1e-14);
  const Eigen::VectorXd fd =
      fd_gradient([&](const Eigen::VectorXd& x) { return huber_loss<double>(shaped(x, 1, 6), t, 1.0); }, flat(p));
  EXPECT_LT(rel_error(flat(g), fd), 1e-6);
  // A random case with another delta.
  const Eigen::MatrixXd p2 = random_matrix(4, 4, 3, 2.0), t2 = random_matrix(4, 4, 4);
  huber_loss<double>(p2, t2, 0.5, &g);
  const Eigen::VectorXd fd2 = fd_gradient(
      [&](const Eigen::VectorXd& x) { return huber_loss<double>(shaped(x, 4, 4), t2, 0.5); }, flat(p2));
  EXPECT_LT(rel_error(flat(g), fd2), 1e-6);
  EXPECT_THROW(huber_loss<double>(p2, t2, 0.0), std::invalid_argument);
  EXPECT_THROW(mse_loss<double>(p2, t), std::invalid_argument);
}

// ---------------------------------------------------------------- diagonal Gaussian

struct GaussCase {
  Eigen::MatrixXd mean = random_matrix(3, 6, 10);
  Eigen::VectorXd log_std = (Eigen::VectorXd(3) << -0.5, 0.1, 0.7).finished();
  Eigen::MatrixXd actions = random_matrix(3, 6, 11, 1.5);
  Eigen::RowVectorXd w = random_matrix(1, 6, 12);
};

TEST(DiagGaussian, LogProbMatchesDirectFormula) {
  GaussCase c;
  const Eigen::RowVectorXd lp = G::log_prob(c.mean, c.log_std, c.actions);
  for (int b = 0; b < 6; ++b) {
    double want = 0;
    for (int i = 0; i < 3; ++i) {
      const double s = std::exp(c.log_std(i));
      const double z = (c.actions(i, b) - c.mean(i, b)) / s;
      want += -0.5 * z * z - std::log(s * std::sqrt(2 * M_PI));
    }
    EXPECT_NEAR(lp(b), want, 1e-12);
  }
}

TEST(DiagGaussian, LogProbGradientsMatchFiniteDifferences) {
  GaussCase c;
  Eigen::MatrixXd dmean = Eigen::MatrixXd::Zero(3, 6);
  Eigen::VectorXd dls = Eigen::VectorXd::Zero(3);
  G::log_prob_backward(c.mean, c.log_std, c.actions, c.w, dmean, dls);
  auto L = [&](const Eigen::MatrixXd& m, const Eigen::VectorXd& ls) {
    return G::log_prob(m, ls, c.actions).dot(c.w);
  };
  const Eigen::VectorXd fdm =
      fd_gradient([&](const Eigen::VectorXd& x) { return L(shaped(x, 3, 6), c.log_std); }, flat(c.mean));
  const Eigen::VectorXd fds = fd_gradient([&](const Eigen::VectorXd& x) { return L(c.mean, x); }, c.log_std);
  EXPECT_LT(rel_error(flat(dmean), fdm), 1e-6);
  EXPECT_LT(rel_error(dls, fds), 1e-6);
}

TEST(DiagGaussian, EntropyAndItsGradient) {
  GaussCase c;
  double want = 0;
  for (int i = 0; i < 3; ++i) want += 0.5 * std::log(2 * M_PI * M_E * std::exp(2 * c.log_std(i)));
  EXPECT_NEAR(G::entropy(c.log_std), want, 1e-12);
  Eigen::VectorXd d = Eigen::VectorXd::Zero(3);
  G::entropy_backward(c.log_std, 0.7, d);
  const Eigen::VectorXd fd = fd_gradient([&](const Eigen::VectorXd& x) { return 0.7 * G::entropy(x); }, c.log_std);
  EXPECT_LT(rel_error(d, fd), 1e-6);
}

TEST(DiagGaussian, KlValueGradientsAndMonteCarlo) {
  GaussCase c;
  const Eigen::MatrixXd mean_new = c.mean + random_matrix(3, 6, 13, 0.4);
  const Eigen::VectorXd ls_new = c.log_std + random_matrix(3, 1, 14, 0.3);
  EXPECT_LT(G::kl(c.mean, c.log_std, c.mean, c.log_std).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::RowVectorXd kl = G::kl(c.mean, c.log_std, mean_new, ls_new);
  EXPECT_GT(kl.minCoeff(), 0.0);
  // Gradients w.r.t. the new distribution.
  Eigen::MatrixXd dmean = Eigen::MatrixXd::Zero(3, 6);
  Eigen::VectorXd dls = Eigen::VectorXd::Zero(3);
  G::kl_backward(c.mean, c.log_std, mean_new, ls_new, c.w, dmean, dls);
  auto L = [&](const Eigen::MatrixXd& m, const Eigen::VectorXd& ls) { return G::kl(c.mean, c.log_std, m, ls).dot(c.w); };
  const Eigen::VectorXd fdm =
      fd_gradient([&](const Eigen::VectorXd& x) { return L(shaped(x, 3, 6), ls_new); }, flat(mean_new));
  const Eigen::VectorXd fds = fd_gradient([&](const Eigen::VectorXd& x) { return L(mean_new, x); }, ls_new);
  EXPECT_LT(rel_error(flat(dmean), fdm), 1e-6);
  EXPECT_LT(rel_error(dls, fds), 1e-6);
  // KL(o‖n) = E_o[log o − log n], estimated from 20000 draws of sample 0.
  Rng rng(15);
  const int n = 20000;
  const Eigen::MatrixXd m0 = c.mean.col(0).replicate(1, n), m1 = mean_new.col(0).replicate(1, n);
  Eigen::MatrixXd a;
  G::sample(m0, c.log_std, rng, a);
  const double mc = (G::log_prob(m0, c.log_std, a) - G::log_prob(m1, ls_new, a)).mean();
  EXPECT_NEAR(mc, kl(0), 0.03 + 0.03 * kl(0));
}

TEST(DiagGaussian, SamplesHaveTheRequestedMomentsAndAreReproducible) {
  const int n = 50000;
  Eigen::MatrixXd mean(2, n);
  mean.row(0).setConstant(1.5);
  mean.row(1).setConstant(-2.0);
  Eigen::VectorXd ls(2);
  ls << std::log(0.5), std::log(2.0);
  Rng rng(16), rng2(16);
  Eigen::MatrixXd a, b;
  G::sample(mean, ls, rng, a);
  G::sample(mean, ls, rng2, b);
  EXPECT_EQ(a, b);
  const Eigen::VectorXd mu = a.rowwise().mean();
  const Eigen::VectorXd sd = ((a.colwise() - mu).array().square().rowwise().mean()).sqrt();
  EXPECT_NEAR(mu(0), 1.5, 0.02);
  EXPECT_NEAR(mu(1), -2.0, 0.06);
  EXPECT_NEAR(sd(0), 0.5, 0.01);
  EXPECT_NEAR(sd(1), 2.0, 0.04);
}

// ---------------------------------------------------------------- tanh-squashed Gaussian

TEST(TanhGaussian, LogProbMatchesChangeOfVariablesAndIsStable) {
  TG tg;
  const Eigen::MatrixXd mean = random_matrix(2, 5, 20);
  const Eigen::MatrixXd ls = random_matrix(2, 5, 21, 0.5);
  const Eigen::MatrixXd eps = random_matrix(2, 5, 22);
  TG::Sample s;
  tg.evaluate(mean, ls, eps, s);
  for (int b = 0; b < 5; ++b) {
    double want = 0;
    for (int i = 0; i < 2; ++i) {
      const double sd = std::exp(ls(i, b)), u = mean(i, b) + sd * eps(i, b);
      EXPECT_NEAR(s.action(i, b), std::tanh(u), 1e-15);
      // Gaussian density of u, divided by |da/du| = 1 − tanh²u.
      want += -0.5 * eps(i, b) * eps(i, b) - std::log(sd * std::sqrt(2 * M_PI)) -
              std::log(1 - std::tanh(u) * std::tanh(u));
    }
    EXPECT_NEAR(s.log_prob(b), want, 1e-10);
  }
  // Far in the tails the naive log(1 − tanh²) is −inf; the stable form is
  // log(4) − 2|u| + O(e^{−2|u|}).
  Eigen::MatrixXd big(1, 2), zero = Eigen::MatrixXd::Zero(1, 2), e0 = Eigen::MatrixXd::Zero(1, 2);
  big << 30.0, -40.0;
  tg.evaluate(big, zero, e0, s);
  EXPECT_TRUE(s.log_prob.allFinite());
  EXPECT_NEAR(s.log1m_a2(0, 0), std::log(4.0) - 60.0, 1e-9);
  EXPECT_NEAR(s.log1m_a2(0, 1), std::log(4.0) - 80.0, 1e-9);
  TanhGaussianT<float> tf;
  TanhGaussianT<float>::Sample sf;
  tf.evaluate(big.cast<float>(), zero.cast<float>(), e0.cast<float>(), sf);
  EXPECT_TRUE(sf.log_prob.allFinite());
}

TEST(TanhGaussian, DensityIntegratesToOneIn1D) {
  // ∫ π(a) da over (−1, 1) via the sample's log π at a grid of u values.
  TG tg;
  const int n = 20001;
  const double mu = 0.4, ls = std::log(0.8);
  Eigen::MatrixXd mean = Eigen::MatrixXd::Constant(1, n, mu), lsm = Eigen::MatrixXd::Constant(1, n, ls), eps(1, n);
  for (int k = 0; k < n; ++k) eps(0, k) = -8.0 + 16.0 * k / (n - 1);
  TG::Sample s;
  tg.evaluate(mean, lsm, eps, s);
  double integral = 0;
  for (int k = 0; k + 1 < n; ++k)
    integral += 0.5 * (std::exp(s.log_prob(k)) + std::exp(s.log_prob(k + 1))) * (s.action(0, k + 1) - s.action(0, k));
  EXPECT_NEAR(integral, 1.0, 1e-4);
}

TEST(TanhGaussian, ReparameterizedGradientsMatchFiniteDifferences) {
  TG tg;
  const Eigen::MatrixXd mean = random_matrix(3, 4, 30);
  Eigen::MatrixXd ls = random_matrix(3, 4, 31, 0.6);
  ls(0, 0) = 3.5;    // above the clamp: no gradient
  ls(1, 2) = -25.0;  // below the clamp: no gradient
  const Eigen::MatrixXd eps = random_matrix(3, 4, 32);
  const Eigen::MatrixXd ga = random_matrix(3, 4, 33);  // dL/da
  const Eigen::RowVectorXd gl = random_matrix(1, 4, 34);  // dL/dlogπ
  TG::Sample s;
  tg.evaluate(mean, ls, eps, s);
  Eigen::MatrixXd dmean = Eigen::MatrixXd::Zero(3, 4), dls = Eigen::MatrixXd::Zero(3, 4);
  tg.backward(ls, s, ga, gl, dmean, dls);
  auto L = [&](const Eigen::MatrixXd& m, const Eigen::MatrixXd& l) {
    TG::Sample t;
    tg.evaluate(m, l, eps, t);
    return (t.action.array() * ga.array()).sum() + t.log_prob.dot(gl);
  };
  const Eigen::VectorXd fdm = fd_gradient([&](const Eigen::VectorXd& x) { return L(shaped(x, 3, 4), ls); }, flat(mean));
  const Eigen::VectorXd fds = fd_gradient([&](const Eigen::VectorXd& x) { return L(mean, shaped(x, 3, 4)); }, flat(ls));
  EXPECT_LT(rel_error(flat(dmean), fdm), 1e-6);
  EXPECT_LT(rel_error(flat(dls), fds), 1e-6);
  EXPECT_EQ(dls(0, 0), 0.0);
  EXPECT_EQ(dls(1, 2), 0.0);
  // Separately: the gradient of the action alone, and of log π alone.
  Eigen::MatrixXd dm2 = Eigen::MatrixXd::Zero(3, 4), dl2 = Eigen::MatrixXd::Zero(3, 4);
  tg.backward(ls, s, Eigen::MatrixXd::Zero(3, 4), Eigen::RowVectorXd::Ones(4), dm2, dl2);
  EXPECT_LT((dm2 - 2 * s.action).cwiseAbs().maxCoeff(), 1e-12);  // ∂logπ/∂μ = 2a
}

TEST(TanhGaussian, SampleIsReproducibleAndBounded) {
  TanhGaussianT<float> tg;
  const Eigen::MatrixXf mean = random_matrix(12, 100, 40, 3.0).cast<float>();
  const Eigen::MatrixXf ls = random_matrix(12, 100, 41).cast<float>();
  Rng r1(42), r2(42);
  TanhGaussianT<float>::Sample a, b;
  tg.sample(mean, ls, r1, a);
  tg.sample(mean, ls, r2, b);
  EXPECT_EQ(a.action, b.action);
  EXPECT_LE(a.action.cwiseAbs().maxCoeff(), 1.0f);
  EXPECT_TRUE(a.log_prob.allFinite());
  EXPECT_EQ(TanhGaussianT<float>::mode(mean), mean.array().tanh().matrix());
}

}  // namespace
}  // namespace s2c::nn
