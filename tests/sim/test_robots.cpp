#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "backend/base/rng.h"
#include "backend/sim/robots/go2/action_law.h"
#include "backend/sim/robots/go2walk/go2walk.h"
#include "backend/sim/robots/registry.h"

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

// assets/world/field.xml sizes each game's contact, constraint and stack
// memory small (training runs thousands of games). Two Go2s driven at each
// other with random joint actions, colliding, falling and lying tangled on
// the turf must stay inside those limits: MuJoCo would otherwise drop
// contacts silently (warnings) or abort (stack).
TEST(Go2, PileUpStaysWithinTheModelsContactAndConstraintLimits) {
  auto w = test::world("go2", "go2");
  sim::EnvOptions o;
  o.absorbing_violations = false;  // keep simulating after the fall
  o.end_on_touchdown = false;
  sim::Env env(w, 7, o);
  s2c::Rng rng(3);
  int max_con = 0, max_efc = 0, warnings[3] = {0, 0, 0};
  for (int episode = 0; episode < 4; ++episode) {
    env.reset_to({game::Pose2{0.0, 0.0, 0.0}, game::Pose2{0.45, 0.05, M_PI}},
                 {game::Vec2{1.5, 0.0}, game::Vec2{-1.5, 0.0}});
    std::vector<double> a0(12), a1(12);
    for (int t = 0; t < 150 && !env.done(); ++t) {
      for (auto& x : a0) x = rng.uniform(-1, 1);
      for (auto& x : a1) x = rng.uniform(-1, 1);
      if (t % 30 == 0) env.robot(t / 30 % 2).push(0, 500, 10);
      env.step({a0.data(), a1.data()});
      max_con = std::max(max_con, env.data()->ncon);
      max_efc = std::max(max_efc, env.data()->nefc);
    }
    EXPECT_LT(env.player(0).cos_tilt + env.player(1).cos_tilt, 1.9) << "someone fell";
    const mjData* d = env.data();  // (reset clears the warning counters)
    warnings[0] += d->warning[mjWARN_CONTACTFULL].number;
    warnings[1] += d->warning[mjWARN_CNSTRFULL].number;
    warnings[2] += d->warning[mjWARN_BADQACC].number;
  }
  const mjData* d = env.data();
  EXPECT_EQ(warnings[0], 0) << "max contacts " << max_con;
  EXPECT_EQ(warnings[1], 0) << "max constraint rows " << max_efc;
  EXPECT_EQ(warnings[2], 0);
  EXPECT_GT(max_con, 8) << "the robots did touch the ground and each other";
  std::printf("pile-up: max %d contacts of %d, %d constraint rows of %d, stack peak %d of %d\n",
              max_con, w->model()->nconmax, max_efc, w->model()->njmax, int(d->maxuse_stack),
              w->model()->nstack);
}

// The capabilities the console, the twin and the UI read instead of a robot's
// name (RobotModel): each says what the model does, for every registered robot.
TEST(RobotCapabilities, EachRegisteredRobotSaysHowItIsDriven) {
  auto w = test::world("go2", "planar");  // a compiled go2 for the joint action law
  for (const auto& name : sim::robot_names()) {
    SCOPED_TRACE(name);
    auto m = sim::make_robot_model(name, w->sim().robots);
    sim::Go2ActionLaw law;
    law.max_step = -1;  // untouched unless the model has a law
    const bool has_law = m->joint_action_law(w->model(), sim::World::prefix(0), law);
    EXPECT_EQ(has_law, m->joint_level());
    EXPECT_EQ(has_law, law.max_step > 0);
    // A velocity-commanded robot scales actions by its limits and tracks a
    // velocity; a joint-level one has neither.
    EXPECT_EQ(m->velocity_limits() != nullptr, name != "go2" && name != "human");
    sim::Measurement meas;
    double a[12];
    EXPECT_EQ(m->velocity_action(meas, {0.5, 0}, 0, a), !m->joint_level()) << "only a joint-level robot cannot";
    // Hardware: only a robot with a low-level driver, which is joint-level.
    EXPECT_TRUE(!m->runs_on_hardware() || m->joint_level());
    // Standing angles: a model with legs poses them, a rigid body has none.
    double angle = 123;
    EXPECT_EQ(m->standing_joint_angle("FL_thigh_joint", angle), m->joint_dim() == 12);
    EXPECT_FALSE(m->standing_joint_angle("no_such_joint", angle));
  }
  auto go2 = sim::make_robot_model("go2", w->sim().robots);
  EXPECT_TRUE(go2->joint_level());
  EXPECT_TRUE(go2->runs_on_hardware());
  auto planar = sim::make_robot_model("planar", w->sim().robots);
  ASSERT_NE(planar->velocity_limits(), nullptr);
  EXPECT_EQ(planar->velocity_limits()->max_forward, w->sim().robots.planar.max_forward);
  auto walk = sim::make_robot_model("go2walk", w->sim().robots);
  ASSERT_NE(walk->velocity_limits(), nullptr);
  EXPECT_EQ(walk->velocity_limits()->max_forward, sim::go2walk_limits(w->sim().robots.go2walk).max_forward);
  EXPECT_FALSE(walk->runs_on_hardware()) << "the walker runs in the twin only";
  // The standing pose is the go2's default pose, joint by joint.
  const sim::Go2Joints pose = sim::go2_default_pose(w->sim().robots.go2);
  for (size_t i = 0; i < 12; ++i) {
    double a_go2 = 0, a_walk = 0;
    ASSERT_TRUE(go2->standing_joint_angle(sim::go2_joint_names()[i], a_go2));
    ASSERT_TRUE(walk->standing_joint_angle(sim::go2_joint_names()[i], a_walk));
    EXPECT_EQ(a_go2, pose[i]);
    EXPECT_EQ(a_walk, pose[i]);
  }
}
