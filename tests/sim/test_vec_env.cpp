#include <gtest/gtest.h>

#include <cstring>

#include "backend/base/rng.h"
#include "backend/sim/observation.h"
#include "backend/sim/vec_env.h"
#include "tests/sim/sim_fixtures.h"

using namespace s2c;

namespace {
// Runs `steps` random steps and returns a fingerprint of every output.
std::vector<float> rollout(std::shared_ptr<const sim::World> w, int n, int threads, int steps,
                           uint64_t seed) {
  ThreadPool pool(threads);
  sim::VecEnv ve(w, n, seed, &pool);
  Rng rng(99);
  std::array<std::vector<float>, 2> a;
  std::vector<float> trace;
  for (int t = 0; t < steps; ++t) {
    for (int p = 0; p < 2; ++p) {
      a[p].resize(size_t(n) * ve.action_dim(p));
      for (auto& x : a[p]) x = float(rng.uniform(-1, 1));
    }
    ve.step({a[0].data(), a[1].data()});
    for (int p = 0; p < 2; ++p) {
      const float* o = ve.policy_obs(p);
      trace.insert(trace.end(), o, o + size_t(n) * ve.policy_obs_dim(p));
      trace.insert(trace.end(), ve.reward(p), ve.reward(p) + n);
    }
    for (int i = 0; i < n; ++i) trace.push_back(ve.done()[i]);
  }
  return trace;
}
}  // namespace

TEST(VecEnv, SameSeedSameTrajectoryBitForBit) {
  auto w = test::world("planar", "planar", "symmetric", /*randomize=*/true);
  auto a = rollout(w, 6, 1, 300, 5), b = rollout(w, 6, 1, 300, 5);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
  auto c = rollout(w, 6, 1, 300, 6);
  EXPECT_NE(std::memcmp(a.data(), c.data(), a.size() * sizeof(float)), 0);
}

TEST(VecEnv, OneThreadEqualsTwoThreads) {
  for (bool dr : {false, true}) {
    auto w = test::world("planar", "planar", "symmetric", dr);
    auto a = rollout(w, 7, 1, 200, 3), b = rollout(w, 7, 2, 200, 3);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << "dr " << dr;
  }
  auto g = test::world("go2", "planar");
  auto a = rollout(g, 3, 1, 40, 3), b = rollout(g, 3, 2, 40, 3);
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
}

TEST(VecEnv, RewardsAreZeroSumAndEpisodesAutoReset) {
  for (auto variant : {"symmetric", "asymmetric"}) {
    auto w = test::world("planar", "planar", variant, true);
    ThreadPool pool(2);
    const int n = 8;
    sim::VecEnv ve(w, n, 1, &pool);
    Rng rng(4);
    std::array<std::vector<float>, 2> a;
    int episodes = 0;
    for (int t = 0; t < 1500; ++t) {
      for (int p = 0; p < 2; ++p) {
        a[p].resize(size_t(n) * ve.action_dim(p));
        for (auto& x : a[p]) x = float(rng.uniform(-1, 1));
      }
      ve.step({a[0].data(), a[1].data()});
      for (int i = 0; i < n; ++i) {
        EXPECT_FLOAT_EQ(ve.reward(0)[i] + ve.reward(1)[i], 0.0f);
        if (ve.done()[i]) {
          ++episodes;
          EXPECT_EQ(ve.env(i).step_count(), 0) << "auto-reset";
        }
      }
      for (auto& [i, s] : ve.finished()) {
        EXPECT_TRUE(s.verdict.terminal);
        EXPECT_GT(s.steps, 0);
        EXPECT_FLOAT_EQ(float(s.reward_sum[0] + s.reward_sum[1]), 0.0f);
      }
    }
    EXPECT_GT(episodes, 8) << variant;
  }
}

TEST(VecEnv, ObservationLayoutsHaveDocumentedSizes) {
  auto w = test::world("go2", "planar");
  ThreadPool pool(1);
  sim::VecEnv ve(w, 2, 1, &pool);
  EXPECT_EQ(ve.filter_obs_dim(0), 64);
  EXPECT_EQ(ve.policy_obs_dim(0), 63);
  EXPECT_EQ(ve.filter_obs_dim(1), 22);
  EXPECT_EQ(ve.policy_obs_dim(1), 27);
  EXPECT_EQ(ve.action_dim(0), 12);
  EXPECT_EQ(ve.action_dim(1), 3);
}

TEST(VecEnv, ContinuingModeKeepsPlayingThroughViolations) {
  auto w = test::world("planar", "planar");
  sim::Env env(w, 1, sim::EnvOptions{false, true});
  double out[3] = {0, 1.0, 0}, still[3] = {0, 0, 0};  // player 0 walks out sideways
  int violations = 0;
  for (int t = 0; t < 600 && !env.done(); ++t) {
    env.step({out, still});
    violations += env.report().margins.violated[0];
  }
  EXPECT_GT(violations, 10);
  EXPECT_TRUE(env.done());
  EXPECT_EQ(env.summary().verdict.cause, game::Cause::TimeOut);
  EXPECT_TRUE(env.summary().violated[0]);
  sim::Env absorbing(w, 1);
  for (int t = 0; t < 200 && !absorbing.done(); ++t) absorbing.step({out, still});
  EXPECT_EQ(absorbing.summary().verdict.cause, game::Cause::OutOfBounds);
}

namespace {
class Halve final : public sim::ActionHook {
 public:
  sim::ActionDecision apply(int, int, int, const float*, const float* proposed,
                            float* executed) override {
    for (int k = 0; k < 3; ++k) executed[k] = 0.5f * proposed[k];
    return {1, 0.5};
  }
};
}  // namespace

TEST(VecEnv, ActionHookChangesTheDynamicsNotTheProposal) {
  auto w = test::world("planar", "planar");
  sim::VecEnv ve(w, 1, 1, nullptr);
  Halve h;
  std::vector<float> a0 = {1, 0, 0}, a1 = {0, 0, 0};
  for (int t = 0; t < 40; ++t) ve.step({a0.data(), a1.data()}, {&h, nullptr});
  EXPECT_NEAR(ve.env(0).player(0).vel.x, 0.5 * w->sim().robots.planar.max_forward, 0.05);
  EXPECT_FLOAT_EQ(ve.executed(0)[0], 0.5f);
  // The policy observation shows the proposal (index 3 = first action entry for planar).
  EXPECT_FLOAT_EQ(ve.policy_obs(0)[3], 1.0f);
  EXPECT_EQ(ve.env(0).summary().interventions[0], 40);
}

TEST(Env, SnapshotRestoreContinuesBitForBit) {
  for (auto robots : {std::pair{"planar", "planar"}, std::pair{"go2", "human"}}) {
    auto w = test::world(robots.first, robots.second, "symmetric", /*randomize=*/true);
    sim::Env a(w, 7), b(w, 8);
    Rng rng(1);
    std::vector<std::vector<double>> acts;
    auto random_step = [&](sim::Env& e, int t) {
      if (int(acts.size()) <= t) {
        std::vector<double> v(20);
        for (auto& x : v) x = rng.uniform(-1, 1);
        acts.push_back(v);
      }
      e.step({acts[t].data(), acts[t].data() + 12});
      if (e.done()) e.reset();
    };
    for (int t = 0; t < 37; ++t) random_step(a, t);
    std::string snap = a.snapshot();
    b.restore(snap);
    for (int t = 37; t < 120; ++t) {
      random_step(a, t);
      random_step(b, t);
      ASSERT_EQ(a.snapshot(), b.snapshot()) << robots.first << " step " << t;
    }
    EXPECT_THROW(b.restore(snap.substr(0, snap.size() / 2)), std::runtime_error);
  }
}

// Env hands the referee's hull distance to the observation builders instead
// of computing it four more times: the observations must be exactly what the
// builders give when they compute it themselves (as the console does), after
// steps, resets and a restore.
TEST(Env, ObservationsEqualThoseBuiltFromThePosesAlone) {
  for (auto robots : {std::pair{"planar", "planar"}, std::pair{"go2", "human"}}) {
    auto w = test::world(robots.first, robots.second, "symmetric", /*randomize=*/true);
    sim::Env env(w, 3), other(w, 4);
    Rng rng(2);
    std::vector<double> a(24);
    auto check = [&](sim::Env& e, int t) {
      for (int p = 0; p < 2; ++p) {
        std::vector<float> got(size_t(e.policy_obs_dim(p))), want(got.size());
        std::vector<float> fgot(size_t(e.filter_obs_dim(p))), fwant(fgot.size());
        e.policy_obs(p, got.data());
        e.filter_obs(p, fgot.data());
        sim::ObsInput in{&w->rules(), &w->sim().obs, &w->robot(p), p, &e.measurement(p),
                         &e.player(1 - p), nullptr, e.time_left_frac()};
        in.closing_ema = &e.closing_ema();  // the referee's: the only non-pose input
        // The policy block shows the proposal; here proposal = executed.
        in.action = e.last_executed(p).data();
        sim::build_policy_obs(in, want.data());
        sim::build_filter_obs(in, fwant.data());
        ASSERT_EQ(got, want) << robots.first << " player " << p << " t " << t;
        ASSERT_EQ(fgot, fwant) << robots.first << " player " << p << " t " << t;
      }
    };
    for (int t = 0; t < 150; ++t) {
      for (auto& x : a) x = rng.uniform(-1, 1);
      env.step({a.data(), a.data() + 12});
      check(env, t);
      if (env.done()) {
        env.reset();
        check(env, t);
      }
    }
    other.restore(env.snapshot());
    check(other, 150);
  }
}
