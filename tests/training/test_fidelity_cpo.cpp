// Fidelity: the CPO line search's acceptance rule (cpo::line_search_accepts)
// follows the reference CPO (safety-starter-agents): a reward improvement is
// demanded only for the feasible cases (optim_case > 1).
#include <gtest/gtest.h>

#include <limits>

#include "training/safe/cpo/cpo_step.h"

using s2c::cpo::line_search_accepts;

namespace {
const double kDelta = 0.01;
}

// Infeasible but recoverable (case 1, c >= 0): the step (x - nu p)/lambda
// moves toward the cost constraint and may lower the reward surrogate. It is
// accepted when KL and cost are in bounds; the old rule (reward gain demanded
// in every case but 0) rejected it, so the policy could not recover.
TEST(FidelityCpo, Case1RecoveryStepMayLoseReward) {
  const double c = 0.05;  // J_C above the budget
  EXPECT_TRUE(line_search_accepts(1, 0.5 * kDelta, kDelta, /*lr0=*/0.0, /*lr1=*/-0.02,
                                  /*lc0=*/0.0, /*lc1=*/-0.03, c));
}

TEST(FidelityCpo, Case0RecoveryStepMayLoseReward) {
  EXPECT_TRUE(line_search_accepts(0, 0.5 * kDelta, kDelta, 0.0, -0.02, 0.0, -0.03, 0.05));
}

// The feasible cases still demand a reward gain.
TEST(FidelityCpo, FeasibleCasesDemandRewardGain) {
  const double c = -0.05;
  for (int k : {2, 3, 4}) {
    EXPECT_FALSE(line_search_accepts(k, 0.5 * kDelta, kDelta, 0.0, -0.02, 0.0, 0.0, c)) << k;
    EXPECT_TRUE(line_search_accepts(k, 0.5 * kDelta, kDelta, 0.0, 0.02, 0.0, 0.0, c)) << k;
  }
}

// KL, finiteness and the cost bound hold in every case.
TEST(FidelityCpo, KlAndCostBoundsInEveryCase) {
  for (int k = 0; k <= 4; ++k) {
    const double c = k <= 1 ? 0.05 : -0.05;
    // KL above delta.
    EXPECT_FALSE(line_search_accepts(k, 2 * kDelta, kDelta, 0.0, 0.02, 0.0, -0.01, c)) << k;
    // Not finite.
    EXPECT_FALSE(line_search_accepts(k, 0.5 * kDelta, kDelta, 0.0,
                                     std::numeric_limits<double>::quiet_NaN(), 0.0, -0.01, c))
        << k;
    // Cost rose by more than max(0, -c).
    EXPECT_FALSE(line_search_accepts(k, 0.5 * kDelta, kDelta, 0.0, 0.02, 0.0, 0.06 + (c < 0 ? -c : 0), c))
        << k;
    // Cost within max(0, -c): accepted.
    EXPECT_TRUE(line_search_accepts(k, 0.5 * kDelta, kDelta, 0.0, 0.02, 0.0, c < 0 ? 0.5 * -c : 0.0, c))
        << k;
  }
}
