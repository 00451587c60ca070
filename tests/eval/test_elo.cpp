// Elo by Bradley–Terry MM: the known cases of ALGORITHMS.md §7 against values
// derived by hand, an independent Newton maximisation of the likelihood, and
// the bootstrap (deterministic under a seed, independent of the thread count,
// intervals around the point estimate).
#include <gtest/gtest.h>

#include <cmath>

#include "backend/base/rng.h"
#include "synthetic.h"
#include "training/eval/elo.h"

using namespace s2c;
using namespace s2c::eval;

TEST(Elo, TwoPlayersMatchTheClosedForm) {
  // wins {{0,2},{1,0}} with 0.01 smoothing: W01 = 2.01, W10 = 1.01. With two
  // players the MLE is γ0/γ1 = W01/W10, so R0 - R1 = 400 log10(2.01/1.01).
  auto r = elo_ratings({{0, 2}, {1, 0}});
  ASSERT_EQ(r.size(), 2u);
  const double d = 400 * std::log10(2.01 / 1.01);  // 119.55...
  EXPECT_GT(r[0], r[1]);
  EXPECT_NEAR(r[1], 0.0, 1e-9);  // min = 0
  EXPECT_NEAR(r[0], d, 1e-6);
  EloOptions mean;
  mean.anchor = EloAnchor::mean;
  auto m = elo_ratings({{0, 2}, {1, 0}}, {}, mean);
  EXPECT_NEAR(m[0], d / 2, 1e-6);
  EXPECT_NEAR(m[1], -d / 2, 1e-6);
  // Without smoothing the ratio is exactly 2.
  EloOptions raw;
  raw.smoothing = 0;
  EXPECT_NEAR(elo_ratings({{0, 2}, {1, 0}}, {}, raw)[0], 400 * std::log10(2.0), 1e-6);
}

TEST(Elo, ThreePlayersMatchTheHandDerivedValues) {
  // wins {{0,4,2},{1,0,2},{3,3,0}} + 0.01: every pair has N = 5.02 games, A
  // and C both score 6.02, B 3.02. The likelihood equations then have the
  // solution γA = γC = a, γB = b with 6.02 = 5.02 (a/(a+b) + 1/2), i.e.
  // a/(a+b) = 3.51/5.02, a/b = 3.51/1.51 = 7.02/3.02.
  auto fit = fit_bradley_terry({{0, 4, 2}, {1, 0, 2}, {3, 3, 0}});
  EXPECT_TRUE(fit.converged);
  double sum = 0;
  for (double g : fit.gamma) sum += g;
  EXPECT_NEAR(sum, 1.0, 1e-12);
  auto r = elo_ratings({{0, 4, 2}, {1, 0, 2}, {3, 3, 0}});
  EXPECT_NEAR(r[0], r[2], 1e-6);
  EXPECT_GT(r[0], r[1]);
  EXPECT_NEAR(r[1], 0.0, 1e-9);
  EXPECT_NEAR(r[0], 400 * std::log10(7.02 / 3.02), 1e-6);  // 146.6...
  // Draws count one half: a draw matrix gives the same as half its counts as wins.
  auto d1 = elo_ratings({{0, 3}, {1, 0}}, {{0, 2}, {2, 0}});
  auto d2 = elo_ratings({{0, 4}, {2, 0}});
  EXPECT_NEAR(d1[0], d2[0], 1e-9);
}

namespace {

// Independent check: maximise the Bradley–Terry log-likelihood
//   L(θ) = Σ_{i != j} W_ij (θ_i − log(e^θ_i + e^θ_j))
// by Newton's method with θ_0 = 0 fixed (Gaussian elimination on the rest).
std::vector<double> newton_mle(const Matrix& W) {
  const int n = int(W.size());
  std::vector<double> th(n, 0.0);
  for (int it = 0; it < 100; ++it) {
    std::vector<double> g(n, 0.0);
    Matrix H(n, std::vector<double>(n, 0.0));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (i == j) continue;
        const double N = W[i][j] + W[j][i];
        const double p = 1 / (1 + std::exp(th[j] - th[i]));
        g[i] += W[i][j] - N * p;
        H[i][i] -= N * p * (1 - p);
        H[i][j] += N * p * (1 - p);
      }
    // Solve H' d = -g' over indices 1..n-1.
    const int m = n - 1;
    Matrix A(m, std::vector<double>(m + 1));
    for (int r = 0; r < m; ++r) {
      for (int c = 0; c < m; ++c) A[r][c] = H[r + 1][c + 1];
      A[r][m] = -g[r + 1];
    }
    for (int c = 0; c < m; ++c) {
      int piv = c;
      for (int r = c + 1; r < m; ++r)
        if (std::abs(A[r][c]) > std::abs(A[piv][c])) piv = r;
      std::swap(A[c], A[piv]);
      for (int r = 0; r < m; ++r) {
        if (r == c) continue;
        const double f = A[r][c] / A[c][c];
        for (int k = c; k <= m; ++k) A[r][k] -= f * A[c][k];
      }
    }
    double step = 0;
    for (int r = 0; r < m; ++r) {
      const double d = A[r][m] / A[r][r];
      th[r + 1] += d;
      step = std::max(step, std::abs(d));
    }
    if (step < 1e-14) break;
  }
  return th;
}

}  // namespace

TEST(Elo, AgreesWithDirectLikelihoodMaximisation) {
  Rng rng(17);
  for (int trial = 0; trial < 5; ++trial) {
    const int n = 3 + trial;
    Matrix wins(n, std::vector<double>(n, 0.0)), smoothed = wins;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (i != j) {
          wins[i][j] = double(rng.below(20));
          smoothed[i][j] = wins[i][j] + 0.01;
        }
    auto r = elo_ratings(wins);
    auto th = newton_mle(smoothed);
    for (int i = 1; i < n; ++i)
      EXPECT_NEAR(r[i] - r[0], 400 / std::log(10.0) * (th[i] - th[0]), 1e-5) << "trial " << trial << " i " << i;
  }
}

TEST(Elo, Quantile) {
  EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(quantile({7}, 0.975), 7.0);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
}

namespace {
PairTable small_pool() {
  std::vector<test::SynthMethod> ms = {{"s2c", 150, 0.1}, {"et", 50, 0.2}, {"cpo", -80, 0.3}, {"cpo+f", -40, 0.1}};
  return build_pair_table(test::synthetic_games(ms, 2, 6, true, 21));
}
}  // namespace

TEST(EloPool, MethodRatingIsTheMeanOfItsSeedsAndAnchored) {
  auto t = small_pool();
  BootstrapOptions none;
  none.replicates = 0;
  auto r = rate_pool(t, {}, none);
  ASSERT_EQ(r.methods.size(), 4u);
  EXPECT_TRUE(r.converged);
  double lowest = 1e300;
  for (size_t m = 0; m < r.methods.size(); ++m) {
    double s = 0;
    int k = 0;
    for (int i = 0; i < t.size(); ++i)
      if (t.method_of[i] == int(m)) s += r.player_rating[i], ++k;
    EXPECT_NEAR(r.method_rating[m], s / k, 1e-9);
    lowest = std::min(lowest, r.method_rating[m]);
    EXPECT_TRUE(std::isnan(r.method_ci[m].lo));
  }
  EXPECT_NEAR(lowest, 0.0, 1e-9);
  // The strongest synthetic method is rated highest, the weakest lowest.
  EXPECT_GT(r.method_rating[0], r.method_rating[1]);  // s2c > et
  EXPECT_GT(r.method_rating[1], r.method_rating[2]);  // et > cpo
  EloOptions mean;
  mean.anchor = EloAnchor::mean;
  auto rm = rate_pool(t, mean, none);
  double s = 0;
  for (double x : rm.method_rating) s += x;
  EXPECT_NEAR(s, 0.0, 1e-9);
  // Differences do not depend on the anchor.
  EXPECT_NEAR(rm.method_rating[0] - rm.method_rating[2], r.method_rating[0] - r.method_rating[2], 1e-9);
}

TEST(EloPool, BootstrapIsDeterministicAndIndependentOfThreads) {
  auto t = small_pool();
  BootstrapOptions b;
  b.replicates = 200;
  b.seed = 42;
  b.threads = 1;
  auto r1 = rate_pool(t, {}, b);
  b.threads = 2;
  auto r2 = rate_pool(t, {}, b);
  auto r3 = rate_pool(t, {}, b);
  b.seed = 43;
  auto r4 = rate_pool(t, {}, b);
  ASSERT_EQ(r1.replicates, 200);
  bool differs = false;
  for (size_t m = 0; m < r1.methods.size(); ++m) {
    EXPECT_EQ(r1.method_ci[m].lo, r2.method_ci[m].lo);
    EXPECT_EQ(r1.method_ci[m].hi, r2.method_ci[m].hi);
    EXPECT_EQ(r2.method_ci[m].lo, r3.method_ci[m].lo);
    EXPECT_EQ(r2.method_ci[m].hi, r3.method_ci[m].hi);
    for (size_t k = 0; k < r1.methods.size(); ++k) EXPECT_EQ(r1.above[m][k], r2.above[m][k]);
    differs |= r1.method_ci[m].lo != r4.method_ci[m].lo || r1.method_ci[m].hi != r4.method_ci[m].hi;
  }
  for (int i = 0; i < t.size(); ++i) {
    EXPECT_EQ(r1.player_ci[i].lo, r2.player_ci[i].lo);
    EXPECT_EQ(r1.player_ci[i].hi, r2.player_ci[i].hi);
  }
  EXPECT_TRUE(differs) << "another seed should give other intervals";
  EXPECT_EQ(r1.unconverged_replicates, 0);
}

TEST(EloPool, IntervalsContainThePointEstimate) {
  auto t = small_pool();
  BootstrapOptions b;
  b.replicates = 300;
  b.seed = 5;
  auto r = rate_pool(t, {}, b);
  for (size_t m = 0; m < r.methods.size(); ++m) {
    EXPECT_LE(r.method_ci[m].lo, r.method_rating[m]) << r.methods[m];
    EXPECT_GE(r.method_ci[m].hi, r.method_rating[m]) << r.methods[m];
    // (The lowest method sits at 0 in most replicates with the min anchor, so
    // only the others must have an interval of positive width.)
    if (r.method_rating[m] > 0) {
      EXPECT_LT(r.method_ci[m].lo, r.method_ci[m].hi) << r.methods[m];
    }
    for (size_t k = 0; k < r.methods.size(); ++k) {
      EXPECT_GE(r.above[m][k], 0.0);
      EXPECT_LE(r.above[m][k] + r.above[k][m], 1.0 + 1e-12);
    }
  }
  for (int i = 0; i < t.size(); ++i) {
    EXPECT_LE(r.player_ci[i].lo, r.player_rating[i]);
    EXPECT_GE(r.player_ci[i].hi, r.player_rating[i]);
  }
  // The strongest method is above the weakest in (almost) every replicate.
  EXPECT_GT(r.above[0][2], 0.95);
}
