#include <gtest/gtest.h>

#include <vector>

#include "training/ppo/gae.h"

using s2c::ppo::compute_gae;

TEST(Gae, MatchesHandComputedValuesWithTerminalsAndBootstrap) {
  // Two environments, three steps, stored time-major [t * N + i]; env 0
  // terminates after step 1.
  const int T = 3, N = 2;
  // env 0: r = 1, 0, 2; v = 0.5, 0.2, 0.4; done = 0, 1, 0. env 1: r = 0.5, 1, -1; v = 1, 0.1, 0.3.
  std::vector<float> r = {1, 0.5f, 0, 1, 2, -1}, v = {0.5f, 1, 0.2f, 0.1f, 0.4f, 0.3f},
                     d = {0, 0, 1, 0, 0, 0}, last = {5, 0.7f}, adv(6), ret(6);
  const double g = 0.9, l = 0.8;
  compute_gae(T, N, r.data(), v.data(), d.data(), last.data(), g, l, adv.data(), ret.data());
  // Layout [t * N + i]. env 0: r = 1, 0, 2 ; v = 0.5, 0.2, 0.4 ; done after t=1.
  double d2 = 2 + g * 5 - 0.4;                  // t=2 bootstraps from last
  double d1 = 0 + 0 - 0.2;                      // terminal: no bootstrap
  double d0 = 1 + g * 0.2 - 0.5;
  double a2 = d2, a1 = d1, a0 = d0 + g * l * a1;
  EXPECT_NEAR(adv[4], a2, 1e-5);
  EXPECT_NEAR(adv[2], a1, 1e-5);
  EXPECT_NEAR(adv[0], a0, 1e-5);
  EXPECT_NEAR(ret[0], a0 + 0.5, 1e-5);
  // env 1: no terminal.
  double e2 = -1 + g * 0.7 - 0.3, e1 = 1 + g * 0.3 - 0.1, e0 = 0.5 + g * 0.1 - 1;
  double b2 = e2, b1 = e1 + g * l * b2, b0 = e0 + g * l * b1;
  EXPECT_NEAR(adv[5], b2, 1e-5);
  EXPECT_NEAR(adv[3], b1, 1e-5);
  EXPECT_NEAR(adv[1], b0, 1e-5);
  EXPECT_NEAR(ret[1], b0 + 1, 1e-5);
}

TEST(Gae, LambdaOneIsTheDiscountedReturnMinusValue) {
  const int T = 5, N = 1;
  std::vector<float> r = {1, 2, 3, 4, 5}, v = {0.3f, 0.1f, -0.2f, 0.4f, 0}, d(5, 0), last = {10},
                     adv(5), ret(5);
  compute_gae(T, N, r.data(), v.data(), d.data(), last.data(), 0.5, 1.0, adv.data(), ret.data());
  double G = 10;
  for (int t = T - 1; t >= 0; --t) {
    G = r[t] + 0.5 * G;
    EXPECT_NEAR(ret[t], G, 1e-4);
  }
}
