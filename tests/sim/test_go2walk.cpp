// go2walk: the go2 under velocity commands through the walker. It tracks a
// command schedule under domain randomization and pushes without falling,
// starts from a stand, continues bit for bit from a snapshot, and a scripted
// attacker on it scores touchdowns.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "backend/base/rng.h"
#include "backend/sim/robots/go2walk/go2walk.h"
#include "backend/sim/controllers.h"
#include "backend/sim/scripted.h"
#include "backend/sim/vec_env.h"
#include "tests/sim/sim_fixtures.h"

using namespace s2c;

namespace {

// A field far larger than the walk, players 40 m apart: nothing but a fall ends it.
std::shared_ptr<const sim::World> open_world(bool randomize) {
  sim::SimConfig s;
  s.player0 = "go2walk";
  s.player1 = "human";
  s.randomization.enabled = randomize;
  s.robots.go2walk.policy = "";  // the gait alone (the shipped residual is tested elsewhere)
  game::Rules r;
  r.variant = "symmetric";
  r.field_length = 90;
  r.field_width = 90;
  r.symmetric.spawn_x = 20;
  r.episode_s = 70;
  return sim::World::build(s, r);
}

struct Segment {
  double vx, vy, wz, seconds;
};

// Body-frame velocity (forward, lateral) and yaw rate of player 0.
std::array<double, 3> body_velocity(const sim::Env& env) {
  const auto& p = env.player(0);
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  return {c * p.vel.x + s * p.vel.y, -s * p.vel.x + c * p.vel.y, p.yaw_rate};
}

struct Tracking {
  double mean_error = 0, mean_yaw_error = 0;
  double worst_turn_error = 0;  // |segment mean yaw rate - command|, worst segment
  bool fell = false;
  double seconds = 0;
};

Tracking run_schedule(const std::vector<Segment>& plan, uint64_t seed, bool randomize, bool pushes) {
  auto w = open_world(randomize);
  sim::Env env(w, seed);
  const sim::PlanarParams lim = sim::go2walk_limits(w->sim().robots.go2walk);
  Rng rng(seed);
  double idle[3] = {0, 0, 0};
  Tracking out;
  double err = 0, yerr = 0;
  int n = 0, t = 0;
  for (const Segment& seg : plan) {
    double turn = 0;
    int turn_n = 0;
    sim::PlanarCommand c{seg.vx, seg.vy, seg.wz};
    double a[3];
    sim::planar_action(lim, c, a);
    const int steps = int(seg.seconds / w->rules().control_dt);
    for (int k = 0; k < steps; ++k, ++t) {
      if (pushes && t % 200 == 100) {  // every 4 s: 60 N for 0.1 s in a random direction
        const double ang = rng.uniform(-M_PI, M_PI);
        env.robot(0).push(60 * std::cos(ang), 60 * std::sin(ang), 20);
      }
      env.step({a, idle});
      if (env.done()) {
        out.fell = env.summary().verdict.cause == game::Cause::Fell;
        out.seconds = env.time();
        ADD_FAILURE() << "episode ended at " << env.time() << " s: "
                      << game::cause_name(env.summary().verdict.cause);
        return out;
      }
      if (k >= 50) {  // one second to ramp and settle after each change
        auto v = body_velocity(env);
        err += std::hypot(v[0] - seg.vx, v[1] - seg.vy);
        yerr += std::abs(v[2] - seg.wz);
        ++n;
        turn += v[2];
        ++turn_n;
      }
    }
    out.worst_turn_error = std::max(out.worst_turn_error, std::abs(turn / std::max(turn_n, 1) - seg.wz));
  }
  out.mean_error = err / std::max(n, 1);
  out.mean_yaw_error = yerr / std::max(n, 1);
  out.seconds = env.time();
  return out;
}

const std::vector<Segment> kSchedule = {
    {0.0, 0.0, 0.0, 3},  {0.5, 0.0, 0.0, 6}, {0.8, 0.0, 0.0, 6},  {0.3, 0.3, 0.0, 6},
    {0.0, -0.3, 0.0, 6}, {0.4, 0.0, 1.0, 6}, {-0.4, 0.0, 0.0, 6}, {0.0, 0.0, -1.2, 6},
    {0.6, 0.0, 0.0, 6},  {0.0, 0.0, 0.0, 9},
};

}  // namespace

TEST(Go2Walk, TracksACommandScheduleUnderRandomizationAndPushesFor60s) {
  // Three randomized seeds (friction, payload, PD gains, latency; a 60 N push
  // every 4 s): none falls, the mean velocity error over the seeds is at most
  // 0.15 m/s (no seed above 0.2), and every segment's mean turn rate is
  // within 0.3 rad/s of its command.
  double sum = 0;
  const std::vector<uint64_t> seeds = {1, 2, 3};
  for (uint64_t seed : seeds) {
    Tracking tr = run_schedule(kSchedule, seed, /*randomize=*/true, /*pushes=*/true);
    std::printf("seed %llu: mean velocity error %.3f m/s; yaw rate: mean error %.3f rad/s (the "
                "trot's sway included), worst segment-mean error %.3f rad/s; %.0f s\n",
                (unsigned long long)seed, tr.mean_error, tr.mean_yaw_error, tr.worst_turn_error,
                tr.seconds);
    EXPECT_FALSE(tr.fell) << "seed " << seed;
    EXPECT_GE(tr.seconds, 60.0) << "seed " << seed;
    EXPECT_LE(tr.mean_error, 0.2) << "seed " << seed;
    EXPECT_LE(tr.worst_turn_error, 0.3) << "seed " << seed;
    sum += tr.mean_error;
  }
  EXPECT_LE(sum / double(seeds.size()), 0.15);
}

TEST(Go2Walk, StandsStillOnAZeroCommandAndStartsFromAStand) {
  // Zero command: it steps in place without wandering off.
  Tracking still = run_schedule({{0, 0, 0, 10}}, 5, false, false);
  EXPECT_LE(still.mean_error, 0.08);
  // From the standing reset straight into a forward command: at speed within 2 s.
  auto w = open_world(false);
  sim::Env env(w, 1);
  double a[3] = {0.5 / w->sim().robots.go2walk.max_forward, 0, 0}, idle[3] = {0, 0, 0};
  for (int t = 0; t < 100; ++t) env.step({a, idle});
  EXPECT_NEAR(body_velocity(env)[0], 0.5, 0.2);
  EXPECT_GT(env.player(0).pos.x - (-20.0), 0.4) << "it walked forward";
}

TEST(Go2Walk, UntunedGaitFeedbackTracksWorse) {
  // The feedback terms are what makes the open-loop pattern track: without
  // them the same schedule is tracked much worse (or the robot falls).
  sim::SimConfig s;
  s.player0 = "go2walk";
  s.player1 = "human";
  s.robots.go2walk.policy = "";
  s.robots.go2walk.velocity_gain = 0;
  s.robots.go2walk.integral_gain = 0;
  game::Rules r;
  r.field_length = r.field_width = 90;
  r.symmetric.spawn_x = 20;
  r.episode_s = 70;
  auto w = sim::World::build(s, r);
  sim::Env env(w, 1);
  double a[3] = {0.5 / s.robots.go2walk.max_forward, 0, 0}, idle[3] = {0, 0, 0};
  double err = 0;
  int n = 0;
  for (int t = 0; t < 400 && !env.done(); ++t) {
    env.step({a, idle});
    if (t >= 50) {
      err += std::abs(body_velocity(env)[0] - 0.5);
      ++n;
    }
  }
  Tracking with = run_schedule({{0.5, 0, 0, 8}}, 1, false, false);
  EXPECT_GT(err / std::max(n, 1), 2 * with.mean_error);
}

TEST(Go2Walk, SnapshotRestoreContinuesBitForBit) {
  auto w = test::world("go2walk", "planar", "symmetric", /*randomize=*/true);
  sim::Env a(w, 3), b(w, 4);
  Rng rng(2);
  std::vector<std::array<double, 6>> acts;
  auto step = [&](sim::Env& e, int t) {
    while (int(acts.size()) <= t) {
      std::array<double, 6> v;
      for (auto& x : v) x = rng.uniform(-1, 1);
      acts.push_back(v);
    }
    e.step({acts[size_t(t)].data(), acts[size_t(t)].data() + 3});
    if (e.done()) e.reset();
  };
  for (int t = 0; t < 41; ++t) step(a, t);
  b.restore(a.snapshot());
  for (int t = 41; t < 140; ++t) {
    step(a, t);
    step(b, t);
    ASSERT_EQ(a.snapshot(), b.snapshot()) << "step " << t;
  }
}

TEST(Go2Walk, ScriptedAttackerScoresAgainstAStillDefender) {
  // What `s2c sim --robot go2walk --strategy0 goal --strategy1 still` plays:
  // 8 randomized games, the scripted attacker walks around the defender.
  auto w = test::world("go2walk", "planar", "asymmetric", /*randomize=*/true);
  sim::VecEnv ve(w, 8, 11, nullptr);
  sim::ScriptedController goal("goal", 8, 1), still("still", 8, 2);
  std::vector<float> a0(8 * 3), a1(8 * 3);
  std::map<std::string, int> outcomes;
  int episodes = 0, touchdowns = 0;
  for (int t = 0; t < 2000 && episodes < 16; ++t) {
    goal.act(ve, 0, a0.data());
    still.act(ve, 1, a1.data());
    ve.step({a0.data(), a1.data()});
    goal.after_step(ve);
    still.after_step(ve);
    for (const auto& [i, sum] : ve.finished()) {
      ++episodes;
      ++outcomes[game::cause_name(sum.verdict.cause)];
      touchdowns += sum.verdict.cause == game::Cause::Touchdown && sum.verdict.winner == 0;
    }
  }
  for (const auto& [k, n] : outcomes) std::printf("  %s: %d\n", k.c_str(), n);
  // The untrained scripted line and the gait alone: most games are won
  // (a still planar defender never wins against the planar attacker either
  // way); a fall is rare. Scoring drops to 0 with a robot that cannot walk.
  ASSERT_GE(episodes, 16);
  EXPECT_GE(touchdowns, 12) << "of " << episodes;
  EXPECT_LE(outcomes["fell"], 1);
}
