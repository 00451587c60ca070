#include "training/walker/eval.h"

#include <algorithm>
#include <cmath>

#include "backend/base/rng.h"
#include "backend/sim/env.h"
#include "backend/sim/robots/go2walk/go2walk.h"
#include "backend/sim/world.h"

namespace s2c::walker {

namespace {

// A field far larger than the walk, players 40 m apart: nothing but a fall ends it.
std::shared_ptr<const sim::World> open_world(sim::SimConfig s, const std::string& policy, bool randomize) {
  s.player0 = "go2walk";
  s.player1 = "human";
  s.randomization.enabled = randomize;
  s.robots.go2walk.policy = policy;
  game::Rules r;
  r.variant = "symmetric";
  r.field_length = 90;
  r.field_width = 90;
  r.symmetric.spawn_x = 20;
  r.episode_s = 70;
  return sim::World::build(s, r);
}

std::array<double, 3> body_velocity(const sim::Env& env) {
  const auto& p = env.player(0);
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  return {c * p.vel.x + s * p.vel.y, -s * p.vel.x + c * p.vel.y, p.yaw_rate};
}

}  // namespace

const std::vector<Segment>& schedule_60s() {
  static const std::vector<Segment> k = {
      {0.0, 0.0, 0.0, 3},  {0.5, 0.0, 0.0, 6}, {0.8, 0.0, 0.0, 6},  {0.3, 0.3, 0.0, 6},
      {0.0, -0.3, 0.0, 6}, {0.4, 0.0, 1.0, 6}, {-0.4, 0.0, 0.0, 6}, {0.0, 0.0, -1.2, 6},
      {0.6, 0.0, 0.0, 6},  {0.0, 0.0, 0.0, 9},
  };
  return k;
}

ScheduleResult run_schedule(const sim::SimConfig& sim, const std::string& policy,
                            const std::vector<Segment>& plan, uint64_t seed, bool randomize,
                            bool pushes) {
  auto w = open_world(sim, policy, randomize);
  sim::Env env(w, seed);
  const sim::PlanarParams lim = sim::go2walk_limits(w->sim().robots.go2walk);
  Rng rng(seed);
  const double idle[3] = {0, 0, 0};
  ScheduleResult out;
  double err = 0, yerr = 0;
  int n = 0, t = 0;
  for (const Segment& seg : plan) {
    SegmentResult sr;
    sr.command = seg;
    double turn = 0;
    int sn = 0;
    double a[3];
    sim::planar_action(lim, sim::PlanarCommand{seg.vx, seg.vy, seg.wz}, a);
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
        break;
      }
      if (k >= 50) {  // one second to ramp and settle after each change
        const auto v = body_velocity(env);
        const double e = std::hypot(v[0] - seg.vx, v[1] - seg.vy), ye = std::abs(v[2] - seg.wz);
        err += e;
        yerr += ye;
        ++n;
        sr.error += e;
        sr.yaw_error += ye;
        turn += v[2];
        ++sn;
      }
    }
    if (sn > 0) {
      sr.error /= sn;
      sr.yaw_error /= sn;
      sr.turn_error = std::abs(turn / sn - seg.wz);
    }
    out.segments.push_back(sr);
    if (env.done()) break;
  }
  out.mean_error = err / std::max(n, 1);
  out.mean_yaw_error = yerr / std::max(n, 1);
  if (!env.done()) out.seconds = env.time();
  return out;
}

StartResult standing_start(const sim::SimConfig& sim, const std::string& policy, uint64_t seed) {
  auto w = open_world(sim, policy, false);
  sim::Env env(w, seed);
  const double a[3] = {0.5 / w->sim().robots.go2walk.max_forward, 0, 0}, idle[3] = {0, 0, 0};
  const double x0 = env.player(0).pos.x;
  StartResult out;
  for (int t = 0; t < 100 && !env.done(); ++t) env.step({a, idle});
  out.fell = env.done() && env.summary().verdict.cause == game::Cause::Fell;
  out.speed = body_velocity(env)[0];
  out.distance = env.player(0).pos.x - x0;
  return out;
}

}  // namespace s2c::walker
