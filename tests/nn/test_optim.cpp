// Optimizers, gradient clipping and the running normalizer.
#include <gtest/gtest.h>

#include <cmath>

#include "backend/nn/mlp.h"
#include "backend/nn/normalizer.h"
#include "backend/nn/optim.h"
#include "tests/nn/fd.h"

namespace s2c::nn {
namespace {

using test::random_matrix;

// ---------------------------------------------------------------- Adam

TEST(Adam, FirstStepMovesEachParameterByAboutLr) {
  // After one step m̂ = g and v̂ = g², so Δθ = −lr · g / (|g| + eps).
  Adam opt(3, AdamConfig{0.1, 0.9, 0.999, 1e-8, 0.0});
  Eigen::VectorXf p(3), g(3);
  p << 1.0f, 2.0f, 3.0f;
  g << 0.5f, -4.0f, 1e-3f;
  opt.step(p, g);
  EXPECT_NEAR(p(0), 0.9f, 1e-6f);
  EXPECT_NEAR(p(1), 2.1f, 1e-6f);
  EXPECT_NEAR(p(2), 3.0f - 0.1f * 1e-3f / (1e-3f + 1e-8f), 1e-6f);
  EXPECT_EQ(opt.steps(), 1);
}

TEST(Adam, MatchesAHandWrittenReferenceOverSeveralSteps) {
  const AdamConfig c{1e-2, 0.8, 0.95, 1e-5, 0.0};
  Adam opt(2, c);
  Eigen::VectorXf p = Eigen::VectorXf::Constant(2, 1.0f);
  double rp[2] = {1.0, 1.0}, m[2] = {0, 0}, v[2] = {0, 0};
  for (int t = 1; t <= 5; ++t) {
    Eigen::VectorXf g(2);
    g << float(0.3 * t), float(-1.0 / t);
    opt.step(p, g);
    for (int i = 0; i < 2; ++i) {
      m[i] = c.beta1 * m[i] + (1 - c.beta1) * g(i);
      v[i] = c.beta2 * v[i] + (1 - c.beta2) * g(i) * g(i);
      const double mh = m[i] / (1 - std::pow(c.beta1, t)), vh = v[i] / (1 - std::pow(c.beta2, t));
      rp[i] -= c.lr * mh / (std::sqrt(vh) + c.eps);
    }
  }
  EXPECT_NEAR(p(0), rp[0], 1e-5);
  EXPECT_NEAR(p(1), rp[1], 1e-5);
}

TEST(Adam, MinimizesAQuadratic) {
  // f(θ) = ½ Σ aᵢ (θᵢ − cᵢ)², badly scaled.
  Eigen::VectorXf a(4), c(4), p = Eigen::VectorXf::Zero(4);
  a << 100.0f, 1.0f, 0.01f, 10.0f;
  c << 1.0f, -2.0f, 0.5f, 3.0f;
  Adam opt(4, AdamConfig{0.05});
  const float f0 = 0.5f * (a.array() * (p - c).array().square()).sum();
  for (int it = 0; it < 3000; ++it) {
    const Eigen::VectorXf g = (a.array() * (p - c).array()).matrix();
    opt.step(p, g);
    if (it == 2000) opt.set_lr(0.005);  // annealing
  }
  const float f1 = 0.5f * (a.array() * (p - c).array().square()).sum();
  EXPECT_LT(f1, 1e-4f * f0);
  EXPECT_LT((p - c).cwiseAbs().maxCoeff(), 0.05f);
  EXPECT_DOUBLE_EQ(opt.lr(), 0.005);
}

TEST(Adam, AdamWDecaysWeightsDecoupledFromTheGradient) {
  Adam opt = Adam::adamw(2, 0.1, 0.5);
  Eigen::VectorXf p(2);
  p << 2.0f, -4.0f;
  opt.step(p, Eigen::VectorXf::Zero(2));  // zero gradient: only the decay acts
  EXPECT_NEAR(p(0), 2.0f * (1 - 0.05f), 1e-6f);
  EXPECT_NEAR(p(1), -4.0f * (1 - 0.05f), 1e-6f);
  Adam plain(2, AdamConfig{0.1});
  Eigen::VectorXf q(2);
  q << 2.0f, -4.0f;
  plain.step(q, Eigen::VectorXf::Zero(2));
  EXPECT_EQ(q(0), 2.0f);
}

TEST(Adam, StateCanBeReplacedAndResumesIdentically) {
  Adam a(3, AdamConfig{0.01}), b(3, AdamConfig{0.01});
  Eigen::VectorXf pa = Eigen::VectorXf::Ones(3), g = random_matrix(3, 1, 1).cast<float>();
  for (int i = 0; i < 4; ++i) a.step(pa, g);
  Eigen::VectorXf pb = pa;
  b.set_state(a.m(), a.v(), a.steps());
  a.step(pa, g);
  b.step(pb, g);
  EXPECT_EQ(pa, pb);
  EXPECT_THROW(b.set_state(Eigen::VectorXf::Zero(2), a.v(), 1), std::invalid_argument);
  EXPECT_THROW(a.step(pa, Eigen::VectorXf::Zero(4)), std::invalid_argument);
  a.reset();
  EXPECT_EQ(a.steps(), 0);
  EXPECT_EQ(a.m().norm(), 0.0f);
}

// ---------------------------------------------------------------- clipping

TEST(ClipGradNorm, ScalesDownAboveTheLimitOnly) {
  Eigen::VectorXf g(2);
  g << 3.0f, 4.0f;
  EXPECT_FLOAT_EQ(clip_grad_norm(g, 0.5f), 5.0f);
  EXPECT_NEAR(g.norm(), 0.5f, 1e-6f);
  EXPECT_NEAR(g(0) / g(1), 0.75f, 1e-6f);  // direction kept
  Eigen::VectorXf h(2);
  h << 0.1f, 0.2f;
  const Eigen::VectorXf h0 = h;
  EXPECT_NEAR(clip_grad_norm(h, 0.5f), std::sqrt(0.05f), 1e-7f);
  EXPECT_EQ(h, h0);
  Eigen::VectorXf bad(2);
  bad << std::nanf(""), 1.0f;
  EXPECT_TRUE(std::isnan(clip_grad_norm(bad, 1.0f)));
  EXPECT_EQ(bad(1), 1.0f);
}

// ---------------------------------------------------------------- normalizer

TEST(RunningNormalizer, StatisticsMatchDirectComputationOverUnevenBatches) {
  RunningNormalizer n(3);
  Eigen::MatrixXf all(3, 0);
  int seed = 1;
  for (int cols : {1, 7, 100, 3, 250}) {
    Eigen::MatrixXf b = random_matrix(3, cols, uint64_t(seed++), 2.0).cast<float>();
    b.row(1).array() += 5.0f;
    n.update(b);
    Eigen::MatrixXf grown(3, all.cols() + cols);
    grown << all, b;
    all = grown;
  }
  const Eigen::MatrixXd x = all.cast<double>();
  const Eigen::VectorXd mean = x.rowwise().mean();
  const Eigen::VectorXd var = (x.colwise() - mean).array().square().rowwise().mean();
  EXPECT_DOUBLE_EQ(n.count(), double(all.cols()));
  EXPECT_LT((n.mean() - mean).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((n.var() - var).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(RunningNormalizer, NormalizesClipsAndFreezes) {
  RunningNormalizer n(2, 3.0);
  Eigen::MatrixXf data(2, 4);
  data << 0, 2, 4, 6,   // mean 3, var 5
      1, 1, 1, 1;       // constant: var 0 → (x − μ)/√eps = 0
  n.update(data);
  Eigen::MatrixXf x(2, 3);
  x << 3 + std::sqrt(5.0f), 100, -100, 1, 1, 1;
  Eigen::MatrixXf y(2, 3);
  n.normalize(x, y);
  EXPECT_NEAR(y(0, 0), 1.0f, 1e-5f);
  EXPECT_EQ(y(0, 1), 3.0f);
  EXPECT_EQ(y(0, 2), -3.0f);
  EXPECT_EQ(y(1, 0), 0.0f);
  n.normalize(x);  // in place gives the same
  EXPECT_EQ(x, y);
  n.set_frozen(true);
  n.update(Eigen::MatrixXf::Constant(2, 10, 50.0f));
  EXPECT_DOUBLE_EQ(n.count(), 4.0);
  EXPECT_DOUBLE_EQ(n.mean()(0), 3.0);
  // Before any data: identity up to clipping.
  RunningNormalizer fresh(2);
  Eigen::MatrixXf z(2, 1);
  z << 0.5f, -20.0f;
  fresh.normalize(z);
  EXPECT_NEAR(z(0), 0.5f, 1e-6f);
  EXPECT_EQ(z(1), -10.0f);
}

TEST(RunningNormalizer, MergeEqualsOneBigUpdate) {
  const Eigen::MatrixXf a = random_matrix(4, 50, 7).cast<float>(), b = random_matrix(4, 80, 8, 3.0).cast<float>();
  RunningNormalizer one(4), w1(4), w2(4);
  Eigen::MatrixXf ab(4, 130);
  ab << a, b;
  one.update(ab);
  w1.update(a);
  w2.update(b);
  w1.merge(w2.count(), w2.mean(), w2.var());
  EXPECT_DOUBLE_EQ(w1.count(), 130.0);
  EXPECT_LT((w1.mean() - one.mean()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((w1.var() - one.var()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_THROW(one.update(Eigen::MatrixXf::Zero(3, 2)), std::invalid_argument);
  EXPECT_THROW(one.set_state(1, Eigen::VectorXd::Zero(4), -Eigen::VectorXd::Ones(4)), std::invalid_argument);
}

}  // namespace
}  // namespace s2c::nn
