#include <gtest/gtest.h>

#include <cmath>

#include "tests/sim/sim_fixtures.h"

using namespace s2c;

TEST(Go2, StandsFiveSecondsUnderDefaultHold) {
  auto w = test::world("go2", "go2");
  sim::Env env(w, 1);
  std::vector<double> zero(12, 0.0);
  double ref = w->sim().robots.go2.stand_height;
  double lo = 1e9, hi = -1e9;
  for (int t = 0; t < 250; ++t) {  // 5 s at 50 Hz
    env.step({zero.data(), zero.data()});
    if (t >= 25) {  // after settling for half a second
      lo = std::min(lo, env.player(0).height);
      hi = std::max(hi, env.player(0).height);
    }
    ASSERT_GT(env.player(0).cos_tilt, std::cos(10 * M_PI / 180)) << "t=" << t;
  }
  EXPECT_NEAR(lo, ref, 0.05);
  EXPECT_NEAR(hi, ref, 0.05);
  EXPECT_FALSE(env.done()) << "no violation while standing";
}

TEST(Go2, FallsWhenPushedHard) {
  auto w = test::world("go2", "go2");
  sim::Env env(w, 1);
  std::vector<double> zero(12, 0.0);
  for (int t = 0; t < 25; ++t) env.step({zero.data(), zero.data()});
  env.robot(0).push(0, 600, 40);  // 600 N sideways for 0.2 s
  bool fell = false;
  for (int t = 0; t < 100 && !env.done(); ++t) env.step({zero.data(), zero.data()});
  fell = env.done() && env.summary().verdict.cause == game::Cause::Fell &&
         env.summary().verdict.fault == 0;
  EXPECT_TRUE(fell) << "cause " << game::cause_name(env.summary().verdict.cause);
}

TEST(Planar, TracksVelocityCommandWithinLimits) {
  auto w = test::world("planar", "planar");
  sim::Env env(w, 1);
  const auto& P = w->sim().robots.planar;
  double a0[3] = {0.5, 0.0, 0.0}, a1[3] = {0, 0, 0};
  double prev_speed = 0, max_acc = 0;
  for (int t = 0; t < 40; ++t) {
    env.step({a0, a1});
    double s = env.player(0).vel.norm();
    max_acc = std::max(max_acc, (s - prev_speed) / w->rules().control_dt);
    prev_speed = s;
  }
  EXPECT_NEAR(env.player(0).vel.x, 0.5 * P.max_forward, 0.02);
  EXPECT_NEAR(env.player(0).vel.y, 0.0, 0.01);
  EXPECT_LE(max_acc, P.max_accel * 1.05);
  // Body-frame command: turn, then the lateral command moves along the rotated axis.
  double turn[3] = {0, 0, 1.0};
  for (int t = 0; t < 20; ++t) env.step({turn, a1});
  EXPECT_GT(env.player(0).yaw_rate, 0.9 * P.max_yaw_rate);
  // A command takes the time the acceleration limit requires: 0 -> 2 m/s at 4 m/s^2 >= 0.5 s.
  sim::Env e2(w, 2);
  double full[3] = {1.0, 0, 0};
  for (int t = 0; t < 10; ++t) e2.step({full, a1});  // 0.2 s
  EXPECT_LT(e2.player(0).vel.x, 0.2 * P.max_accel + 0.05);
}

TEST(Human, RespectsSpeedAndAccelerationLimits) {
  auto w = test::world("planar", "human");
  sim::Env env(w, 1);
  const auto& H = w->sim().robots.human;
  double a0[3] = {0, 0, 0}, a1[2] = {0.0, 1.0};
  double prev = 0, max_acc = 0, max_speed = 0;
  for (int t = 0; t < 60; ++t) {
    env.step({a0, a1});
    if (env.done()) break;
    double s = env.player(1).vel.norm();
    max_acc = std::max(max_acc, (s - prev) / w->rules().control_dt);
    max_speed = std::max(max_speed, s);
    prev = s;
  }
  EXPECT_LE(max_acc, H.max_accel * 1.05);
  EXPECT_LE(max_speed, H.max_speed * 1.01);
  EXPECT_GT(max_speed, 0.3 * H.max_speed);
}
