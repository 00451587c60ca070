// The console's pure pieces: loop timing, job progress lines, deploy
// manifests, roles, state estimation from hardware-shaped messages, and the
// action laws shared with the simulation (go2 joint increments, planar
// velocity commands).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <fstream>

#include "backend/base/error.h"
#include "backend/console/console.h"
#include "backend/console/estimator.h"
#include "backend/console/jobs.h"
#include "backend/console/methods.h"
#include "backend/console/timing.h"
#include "backend/sim/env.h"
#include "backend/sim/robots/go2/action_law.h"
#include "backend/sim/robots/planar/planar.h"
#include "hardware/twin/twin.h"
#include "tests/console/console_fixtures.h"

using namespace s2c;
using namespace s2c::console;

TEST(ConsoleTiming, QuantilesAndOverrunsOverTheLastSecond) {
  LoopTiming t(20'000);
  int64_t start = 5'000'000;
  for (int k = 0; k < 100; ++k) {
    int64_t work = k == 99 ? 25'000 : 100 + k;  // the last tick overruns its deadline
    t.record(start, start + work, start + 20'000);
    start += 20'000;
  }
  auto s = t.summary(start);
  EXPECT_EQ(s.ticks, 100);
  EXPECT_EQ(s.overruns, 1);
  // Only the last second counts: ticks 51..99, work 151..198 and 25000;
  // the median of 49 is the 25th (nearest rank).
  EXPECT_EQ(s.tick_max_us, 25'000);
  EXPECT_EQ(s.tick_median_us, 175);
  EXPECT_EQ(s.period_jitter_us, 0);
  t.skipped(3);
  EXPECT_EQ(t.summary(start).overruns, 4);
  std::vector<int64_t> v = {5, 1, 4, 2, 3};
  EXPECT_EQ(quantile(v, 0.5), 3);
  EXPECT_EQ(quantile(v, 0.99), 5);
}

TEST(ConsoleJobs, ProgressLinesAreParsed) {
  EXPECT_DOUBLE_EQ(parse_progress("train 12/48 it | 300 steps/s | ETA 1m"), 0.25);
  EXPECT_DOUBLE_EQ(parse_progress("synthesize 5/5 it | 2m10s"), 1.0);
  EXPECT_LT(parse_progress("loading config/x.yaml"), 0);
  EXPECT_LT(parse_progress("0/0"), 0);
}

TEST(ConsoleRoles, SeatsBelongToTheirVariant) {
  EXPECT_EQ(role_seat("attacker", game::Variant::Asymmetric), 0);
  EXPECT_EQ(role_seat("defender", game::Variant::Asymmetric), 1);
  EXPECT_EQ(role_seat("player1", game::Variant::Symmetric), 1);
  EXPECT_EQ(role_seat("player0", game::Variant::Asymmetric), -1);
  EXPECT_EQ(role_seat("", game::Variant::Symmetric), -1);
}

TEST(ConsoleManifest, RoundTripAndOneLineErrors) {
  auto dir = s2c::console::testing::temp_dir();
  DeployManifest m;
  m.robot = "go2";
  m.opponent = "human";
  m.variant = "asymmetric";
  m.methods = {{"s2c", "policies/s2c.ckpt", true}, {"nom", "policies/nom.ckpt", false}};
  write_manifest(dir.string(), m);
  auto back = read_manifest(dir.string());
  EXPECT_EQ(back.robot, "go2");
  ASSERT_EQ(back.methods.size(), 2u);
  EXPECT_TRUE(back.methods[0].filtered);
  EXPECT_EQ(back.methods[1].file, "policies/nom.ckpt");

  auto expect_error = [&](const std::string& json, const std::string& needle) {
    { std::ofstream(dir / "manifest.json") << json; }
    try {
      read_manifest(dir.string());
      FAIL() << "accepted: " << json;
    } catch (const InputError& e) {
      std::string w = e.what();
      EXPECT_NE(w.find("manifest.json"), std::string::npos) << w;
      EXPECT_NE(w.find(needle), std::string::npos) << w;
      EXPECT_EQ(w.find('\n'), std::string::npos) << w;
    }
  };
  expect_error("{", "not JSON");
  expect_error(R"({"format":"s2c-deploy-v9","robot":"go2","variant":"x","methods":[{"name":"a","file":"a"}]})",
               "format");
  expect_error(R"({"format":"s2c-deploy-v1","robot":"go2","variant":"x","methods":[{"name":"a b","file":"a"}]})",
               "methods[0].name");
  expect_error(R"({"format":"s2c-deploy-v1","robot":"go2","variant":"x","methods":[{"name":"a","file":"../a"}]})",
               "methods[0].file");
  expect_error(R"({"format":"s2c-deploy-v1","robot":"go2","variant":"x","methods":[{"name":"a","file":"a"},{"name":"a","file":"b"}]})",
               "duplicate");
  expect_error(R"({"format":"s2c-deploy-v1","robot":"go2","variant":"x","methods":[],"extra":1})", "extra");
  expect_error(R"({"format":"s2c-deploy-v1","robot":"go2","variant":"x","methods":[{"name":"a","file":"a","filtered":"yes"}]})",
               "filtered");
}

TEST(ConsoleMethods, BuiltInsNeedNoTraining) {
  MethodContext ctx;
  ctx.robot = "planar";
  ctx.filter_obs_dim = 20;
  ctx.action_dim = 3;
  auto planar = MethodSet::load("", ctx);
  ASSERT_NE(planar.find("rush"), nullptr);
  EXPECT_EQ(planar.find("rush")->kind, MethodKind::scripted);
  EXPECT_EQ(planar.filter_for(*planar.find("rush"))->kind(), "identity");
  EXPECT_EQ(planar.find("stand"), nullptr);
  ctx.robot = "go2";
  auto go2 = MethodSet::load("", ctx);
  EXPECT_EQ(go2.names(), std::vector<std::string>{"stand"});
  EXPECT_TRUE(go2.find("stand")->plays(0));
  EXPECT_TRUE(go2.find("stand")->plays(1));
}

TEST(ConsoleActionLaw, Go2ActionLawIsTheSimulationsOwn) {
  // The console's joint targets and the simulated robot's come from one law:
  // drive a Go2Robot and the law with the same actions and compare the PD
  // torques the robot writes with the ones the law's targets imply.
  sim::SimConfig sc;
  sc.player0 = "go2";
  sc.player1 = "human";
  game::Rules rules;
  auto world = sim::World::build(sc, rules);
  const mjModel* m = world->model();
  mjData* d = mj_makeData(m);
  auto robot = world->robot(0).bind(m, "p0_");
  robot->reset(nullptr, m, d, rules.spawn(0), {});
  auto law = sim::go2_action_law(sc.robots.go2, m, "p0_");
  sim::Go2Joints target = law.default_pose;
  Rng rng(3);
  const auto& names = sim::go2_joint_names();
  for (int step = 0; step < 30; ++step) {
    double a[12];
    for (double& x : a) x = rng.uniform(-1.5, 1.5);
    if (step == 7) a[4] = std::numeric_limits<double>::quiet_NaN();
    robot->set_action(a);
    law.step(target, a);
    robot->before_substep(m, d, 0);
    for (int i = 0; i < 12; ++i) {
      std::string jn = names[size_t(i)];
      int j = mj_name2id(m, mjOBJ_JOINT, ("p0_" + jn).c_str());
      int act = mj_name2id(m, mjOBJ_ACTUATOR, ("p0_" + jn.substr(0, jn.size() - 6)).c_str());
      double kp = sc.robots.go2.kp[size_t(i % 3)], kd = sc.robots.go2.kd[size_t(i % 3)];
      double tau = kp * (target[size_t(i)] - d->qpos[m->jnt_qposadr[j]]) - kd * d->qvel[m->jnt_dofadr[j]];
      double lim = m->actuator_ctrlrange[2 * act + 1];
      EXPECT_NEAR(d->ctrl[act], std::clamp(tau, -lim, lim), 1e-9) << "step " << step << " joint " << i;
      EXPECT_GE(target[size_t(i)], law.soft_lo[size_t(i)] - 1e-12);
      EXPECT_LE(target[size_t(i)], law.soft_hi[size_t(i)] + 1e-12);
    }
    mj_step(m, d);
  }
  mj_deleteData(d);
}

TEST(ConsoleActionLaw, PlanarVelocityCommandRoundTrips) {
  sim::PlanarParams p;
  for (double a0 : {-1.0, -0.3, 0.0, 0.5, 1.0}) {
    double a[3] = {a0, -0.4 * a0, 0.7}, back[3];
    sim::PlanarCommand c = sim::planar_command(p, a);
    EXPECT_NEAR(c.forward, a0 >= 0 ? a0 * p.max_forward : a0 * p.max_backward, 1e-12);
    sim::planar_action(p, c, back);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(back[i], a[i], 1e-12);
  }
  sim::PlanarCommand fast{99, -99, 1e9};
  double a[3];
  sim::planar_action(p, fast, a);
  EXPECT_EQ(a[0], 1.0);
  EXPECT_EQ(a[1], -1.0);
  EXPECT_EQ(a[2], 1.0);
}

TEST(ConsoleEstimator, MeasurementFromRobotStateAndTrackers) {
  EstimatorParams p;
  p.joints = 12;
  p.robot_hull = {0.29, 0.193, 0.05, 0.0};
  p.human_hull = {0.25, 0.25, 0.25, 0.0};
  p.human_height = 0.9;
  Estimator est(p);
  EXPECT_LT(est.robot_state_age_ms(0), 0);
  // Robot pitched 0.2 rad nose down, IMU yaw drifted to 1.0 rad; the tracker
  // says heading 0.5 rad. Moving at 1 m/s along x.
  const double pitch = 0.2, imu_yaw = 1.0, yaw = 0.5;
  double qy[4], qp[4] = {std::cos(pitch / 2), 0, std::sin(pitch / 2), 0}, qi[4];
  yaw_quat(imu_yaw, qy);
  mju_mulQuat(qi, qy, qp);
  s2c_lcm::robot_state_t st{};
  st.utime = 1;
  for (int k = 0; k < 4; ++k) st.quaternion[k] = float(qi[k]);
  st.gyroscope[2] = 0.3f;
  for (int i = 0; i < 12; ++i) st.q[i] = 0.1f * float(i);
  st.foot_force[0] = 50;
  st.foot_force[1] = 5;
  est.on_robot_state(st, 1000);
  double qt[4];
  yaw_quat(yaw, qt);
  for (int k = 0; k <= 100; ++k) {
    s2c_lcm::tracker_pose_t r{};
    r.utime = 1'000'000 + int64_t(k) * 10'000;
    r.tracker_id = "robot";
    r.position[0] = float(0.01 * k);
    r.position[1] = 0.2f;
    r.position[2] = 0.31f;
    for (int j = 0; j < 4; ++j) r.orientation[j] = float(qt[j]);
    r.valid = true;
    est.on_tracker(r, true, 2000 + k);
    s2c_lcm::tracker_pose_t h = r;
    h.tracker_id = "human";
    h.position[0] = 1.5f;
    est.on_tracker(h, false, 2000 + k);
  }
  sim::Measurement m;
  est.robot(m);
  EXPECT_NEAR(m.planar.pos.x, 1.0, 1e-6);
  EXPECT_NEAR(m.planar.yaw, yaw, 1e-6);
  EXPECT_NEAR(m.planar.vel.x, 1.0, 0.02);
  EXPECT_NEAR(m.planar.vel.y, 0.0, 0.02);
  EXPECT_NEAR(m.planar.cos_tilt, std::cos(pitch), 1e-6);
  EXPECT_NEAR(m.planar.height, 0.31, 1e-6);
  EXPECT_NEAR(quat_yaw(m.quat), yaw, 1e-6);  // tracker heading, IMU tilt
  EXPECT_NEAR(m.q[5], 0.5, 1e-6);
  EXPECT_EQ(m.foot_contact[0], 1.0);
  EXPECT_EQ(m.foot_contact[1], 0.0);
  EXPECT_NEAR(m.ang_vel_body[2], 0.3, 1e-6);
  game::PlayerState hs;
  est.human(hs);
  EXPECT_NEAR(hs.pos.x, 1.5, 1e-6);
  EXPECT_NEAR(hs.vel.x, 0.0, 0.02);
  EXPECT_EQ(hs.height, 0.9);
  EXPECT_NEAR(est.robot_tracker_age_ms(2100 + 100 * 1000), 100.0, 1e-9);
  // An invalid (lost) sample does not refresh the age.
  s2c_lcm::tracker_pose_t lost{};
  lost.utime = 3'000'000;
  lost.tracker_id = "robot";
  lost.valid = false;
  est.on_tracker(lost, true, 900'000);
  EXPECT_NEAR(est.robot_tracker_age_ms(1'002'100), 1000.0, 1e-9);
}

TEST(TwinTrack, ReplayFilesAreCheckedLineByLine) {
  auto dir = s2c::console::testing::temp_dir();
  auto write = [&](const std::string& text) {
    std::ofstream(dir / "t.csv") << text;
    return (dir / "t.csv").string();
  };
  auto t = twin::read_track(write("t,x,y\n0,0,0\n0.5,1,0\n1.0,1,1\n"));
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[2][2], 1.0);
  EXPECT_THROW(twin::read_track(write("0,0,0\n0,1,0\n")), InputError);      // time must increase
  EXPECT_THROW(twin::read_track(write("0,0,0\n1,zero,0\n")), InputError);   // not a number
  EXPECT_THROW(twin::read_track(write("0,0,0,4\n1,1,0,4\n")), InputError);  // four columns
  EXPECT_THROW(twin::read_track((dir / "missing.csv").string()), InputError);
}
