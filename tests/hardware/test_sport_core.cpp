// Sport mode without I/O: the driver's logic (SportCore, injected clock) —
// stand-up sequence, Move per velocity command with the limits, and every
// way to stop (watchdog, stale command, e-stop, state silence, exit) giving
// StopMove then Damp; the Move JSON; and the twin's sport service (calls,
// first-order lag behind a dead time).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "hardware/go2/sport_core.h"
#include "hardware/go2/sport_service.h"

using namespace s2c;
using namespace s2c::go2;
using Cmd = s2c_lcm::robot_cmd_t;

namespace {

constexpr int64_t kWall0 = 1'700'000'000'000'000;  // the console's wall clock (us)

struct Rig {
  Go2BridgeConfig cfg;
  SportCore core;
  int64_t now = 1'000'000;  // monotonic us
  int64_t seq = 1;
  std::vector<SportCall> sent;
  explicit Rig(Go2BridgeConfig c = {}) : cfg(c), core(c, 100) {}
  static Go2BridgeConfig config() { return {}; }

  SportModeState state() const {
    SportModeState s{};
    s.imu_state.quaternion[0] = 1;
    return s;
  }
  bool velocity(double vx, double vy, double wz, int64_t age_us = 0) {
    Cmd c{};
    c.mode = Cmd::MODE_VELOCITY;
    c.seq = seq++;
    c.utime = kWall0 + now - age_us;
    c.dq[0] = float(vx);
    c.dq[1] = float(vy);
    c.dq[2] = float(wz);
    return core.on_command(c, now, kWall0 + now);
  }
  bool mode(int8_t m) {
    Cmd c{};
    c.mode = m;
    c.seq = seq++;
    c.utime = kWall0 + now;
    return core.on_command(c, now, kWall0 + now);
  }
  // Advances time by `ms` in 10 ms ticks, feeding state, collecting the calls.
  void run(int ms, bool feed_state = true) {
    for (int t = 0; t < ms; t += 10) {
      now += 10'000;
      if (feed_state) core.on_state(state(), now);
      for (auto& c : core.tick(now)) sent.push_back(c);
    }
  }
  // The velocity command every 20 ms (the console's 50 Hz) for `ms`.
  void drive(double vx, double vy, double wz, int ms) {
    for (int t = 0; t < ms; t += 20) {
      velocity(vx, vy, wz);
      run(20);
    }
  }
  std::vector<int64_t> apis() const {
    std::vector<int64_t> a;
    for (const auto& c : sent) a.push_back(c.api_id);
    return a;
  }
  // The calls after the last Move (or all, when there was none).
  std::vector<int64_t> after_moves() const {
    std::vector<int64_t> a;
    for (const auto& c : sent) {
      if (c.api_id == sport_api::kMove) a.clear();
      else a.push_back(c.api_id);
    }
    return a;
  }
  int moves() const {
    int n = 0;
    for (const auto& c : sent) n += c.api_id == sport_api::kMove;
    return n;
  }
};

const std::vector<int64_t> kStopThenDamp = {sport_api::kStopMove, sport_api::kDamp};

// Stand up with zero velocity (the planar console's idle/armed command) and walk.
void stand_and_walk(Rig& r) {
  r.run(50);
  r.drive(0, 0, 0, 1700);  // StandUp, BalanceStand after stand_up_s
  ASSERT_EQ(r.core.mode(), SportMode::ready);
  r.drive(0.8, 0.1, 0.5, 400);
}

}  // namespace

TEST(SportCore, NothingIsSentBeforeACommand) {
  Rig r;
  r.run(500);
  EXPECT_TRUE(r.sent.empty());
  EXPECT_EQ(r.core.mode(), SportMode::idle);
  EXPECT_EQ(r.core.robot_state_mode(), 1);
}

TEST(SportCore, ZeroVelocityStandsUpThenEveryCommandIsOneMove) {
  Rig r;
  r.run(50);
  // A nonzero velocity out of damping/idle is refused: never walk off the floor.
  EXPECT_FALSE(r.velocity(0.5, 0, 0));
  EXPECT_EQ(r.core.stats().refused_not_standing, 1);
  r.drive(0, 0, 0, 1000);
  EXPECT_EQ(r.apis(), std::vector<int64_t>{sport_api::kStandUp});
  EXPECT_EQ(r.core.mode(), SportMode::standing_up);
  r.drive(0, 0, 0, 700);  // stand_up_s = 1.5 s has passed
  ASSERT_EQ(r.core.mode(), SportMode::ready);
  ASSERT_GE(r.sent.size(), 2u);
  EXPECT_EQ(r.sent[1].api_id, sport_api::kBalanceStand);
  const size_t before = r.sent.size();
  r.drive(0.8, -0.2, 0.4, 200);  // 10 commands at 50 Hz
  EXPECT_EQ(r.sent.size() - before, 10u);
  const SportCall& last = r.sent.back();
  EXPECT_EQ(last.api_id, sport_api::kMove);
  EXPECT_TRUE(last.noreply);
  auto v = parse_move_parameter(last.parameter);
  ASSERT_TRUE(v.has_value()) << last.parameter;
  EXPECT_NEAR(v->vx, 0.8, 1e-4);
  EXPECT_NEAR(v->vy, -0.2, 1e-4);
  EXPECT_NEAR(v->vyaw, 0.4, 1e-4);
  // Ids are unique and increasing from the seed.
  for (size_t i = 0; i < r.sent.size(); ++i) EXPECT_EQ(r.sent[i].id, 100 + int64_t(i));
  EXPECT_EQ(r.core.robot_state_mode(), 0);
}

TEST(SportCore, VelocitiesAreClampedToTheLimits) {
  Rig r;
  stand_and_walk(r);
  r.drive(9.0, -5.0, 20.0, 20);
  auto v = parse_move_parameter(r.sent.back().parameter);
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->vx, r.cfg.sport.max_vx, 1e-4);
  EXPECT_NEAR(v->vy, -r.cfg.sport.max_vy, 1e-4);
  EXPECT_NEAR(v->vyaw, r.cfg.sport.max_vyaw, 1e-4);
  r.drive(-9.0, 0, 0, 20);
  v = parse_move_parameter(r.sent.back().parameter);
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->vx, -r.cfg.sport.max_vx_back, 1e-4);
  EXPECT_EQ(r.core.stats().clamped, 2);
}

TEST(SportCore, WatchdogGivesStopMoveThenDamp) {
  Rig r;
  stand_and_walk(r);
  const int moves = r.moves();
  r.run(100);  // 0.1 s of silence: within cmd_timeout_s (0.2 s)
  EXPECT_EQ(r.after_moves(), std::vector<int64_t>{});
  r.run(150);  // the watchdog trips; Damp damp_delay_s (0.2 s) after StopMove
  EXPECT_EQ(r.after_moves(), std::vector<int64_t>{sport_api::kStopMove});
  r.run(250);
  EXPECT_EQ(r.after_moves(), kStopThenDamp);
  EXPECT_EQ(r.moves(), moves);
  EXPECT_EQ(r.core.mode(), SportMode::damping);
  EXPECT_EQ(r.core.cause(), SportStopCause::cmd_timeout);
  EXPECT_EQ(r.core.stats().cmd_timeouts, 1);
  r.run(1000);  // once: no repeats
  EXPECT_EQ(r.after_moves(), kStopThenDamp);
  // A nonzero velocity does not start it again; zero stands it up.
  EXPECT_FALSE(r.velocity(0.5, 0, 0));
  EXPECT_TRUE(r.velocity(0, 0, 0));
  r.run(10);
  EXPECT_EQ(r.sent.back().api_id, sport_api::kStandUp);
}

TEST(SportCore, StaleCommandStopsAtOnce) {
  Rig r;
  stand_and_walk(r);
  // utime 0.3 s old (cmd_max_age_s 0.1): refused, and the robot stops.
  EXPECT_FALSE(r.velocity(1.0, 0, 0, 300'000));
  EXPECT_EQ(r.core.stats().refused_stale, 1);
  EXPECT_EQ(r.core.stats().stale_stops, 1);
  EXPECT_EQ(r.core.cause(), SportStopCause::stale_command);
  r.run(300);
  EXPECT_EQ(r.after_moves(), kStopThenDamp);
  // A command from the future is no better.
  Rig f;
  stand_and_walk(f);
  EXPECT_FALSE(f.velocity(1.0, 0, 0, -300'000));
  f.run(300);
  EXPECT_EQ(f.after_moves(), kStopThenDamp);
}

TEST(SportCore, EStopLatchesUntilAStandUp) {
  Go2BridgeConfig cfg;
  cfg.sport.zero_velocity_stands = false;
  Rig r(cfg);
  r.run(50);
  EXPECT_TRUE(r.mode(Cmd::MODE_STAND_UP));
  r.drive(0, 0, 0, 1700);
  ASSERT_EQ(r.core.mode(), SportMode::ready);
  r.drive(1.0, 0, 0, 200);
  EXPECT_TRUE(r.mode(Cmd::MODE_STOP));
  r.run(10);
  EXPECT_EQ(r.after_moves(), std::vector<int64_t>{sport_api::kStopMove});
  r.run(300);
  EXPECT_EQ(r.after_moves().back(), sport_api::kDamp);
  EXPECT_EQ(r.core.robot_state_mode(), 2);
  EXPECT_EQ(r.core.cause(), SportStopCause::estop);
  // Repeated MODE_STOP (the console sends it every tick) sends nothing more.
  const size_t n = r.sent.size();
  for (int i = 0; i < 10; ++i) {
    EXPECT_TRUE(r.mode(Cmd::MODE_STOP));
    r.run(20);
  }
  EXPECT_EQ(r.sent.size(), n);
  EXPECT_FALSE(r.velocity(0.5, 0, 0));
  EXPECT_FALSE(r.velocity(0, 0, 0));  // zero_velocity_stands: false
  EXPECT_EQ(r.core.mode(), SportMode::stopped);
  EXPECT_TRUE(r.mode(Cmd::MODE_STAND_UP));
  r.run(10);
  EXPECT_EQ(r.sent.back().api_id, sport_api::kStandUp);
}

TEST(SportCore, EStopFromIdleStillSendsStopMoveThenDamp) {
  Rig r;
  r.run(50);
  EXPECT_TRUE(r.mode(Cmd::MODE_STOP));
  r.run(300);
  EXPECT_EQ(r.apis(), kStopThenDamp);
}

TEST(SportCore, SilentRobotStops) {
  Rig r;
  stand_and_walk(r);
  for (int t = 0; t < 400; t += 20) {  // commands keep coming, rt/sportmodestate does not
    r.velocity(0.5, 0, 0);
    r.run(20, /*feed_state=*/false);
  }
  EXPECT_EQ(r.after_moves(), kStopThenDamp);
  EXPECT_EQ(r.core.cause(), SportStopCause::state_timeout);
  EXPECT_GE(r.core.stats().refused_no_state, 1);
}

TEST(SportCore, DampingAndSitDownAndExit) {
  Rig r;
  stand_and_walk(r);
  EXPECT_TRUE(r.mode(Cmd::MODE_DAMPING));
  r.run(300);
  EXPECT_EQ(r.after_moves(), kStopThenDamp);
  EXPECT_EQ(r.core.cause(), SportStopCause::commanded);

  Rig s;
  stand_and_walk(s);
  EXPECT_TRUE(s.mode(Cmd::MODE_SIT_DOWN));
  s.run(20);
  EXPECT_EQ(s.after_moves(), (std::vector<int64_t>{sport_api::kStopMove, sport_api::kStandDown}));
  EXPECT_EQ(s.core.mode(), SportMode::lying);

  Rig e;
  stand_and_walk(e);
  e.core.shutdown(e.now);
  EXPECT_FALSE(e.velocity(0.5, 0, 0));
  e.run(300);
  EXPECT_EQ(e.after_moves(), kStopThenDamp);
  EXPECT_TRUE(e.core.idle_queue());
  EXPECT_EQ(e.core.cause(), SportStopCause::shutdown);
}

TEST(SportCore, RefusesJointCommandsOldSeqAndNonFinite) {
  Rig r;
  stand_and_walk(r);
  EXPECT_FALSE(r.mode(Cmd::MODE_POSITION));
  EXPECT_EQ(r.core.stats().refused_wrong_mode, 1);
  r.seq -= 5;
  EXPECT_FALSE(r.velocity(0.3, 0, 0));
  EXPECT_EQ(r.core.stats().refused_out_of_order, 1);
  r.seq += 10;
  EXPECT_FALSE(r.velocity(std::nan(""), 0, 0));
  EXPECT_EQ(r.core.stats().refused_invalid, 1);
  SportModeState bad = r.state();
  bad.velocity[0] = std::nanf("");
  EXPECT_FALSE(r.core.on_state(bad, r.now));
  EXPECT_EQ(r.core.stats().states_bad, 1);
  EXPECT_EQ(r.core.mode(), SportMode::ready);  // refusals change nothing
}

TEST(SportTypes, MoveParameterRoundTripsAndRejectsJunk) {
  auto v = parse_move_parameter(move_parameter({0.25, -0.5, 1.5}));
  ASSERT_TRUE(v);
  EXPECT_DOUBLE_EQ(v->vx, 0.25);
  EXPECT_DOUBLE_EQ(v->vy, -0.5);
  EXPECT_DOUBLE_EQ(v->vyaw, 1.5);
  EXPECT_TRUE(parse_move_parameter("{\"z\": 0, \"y\": 1, \"x\": 2, \"extra\": \"ok\"}"));
  for (const char* bad : {"", "{}", "[1,2,3]", "{\"x\":1,\"y\":2}", "{\"x\":\"1\",\"y\":2,\"z\":3}",
                          "{\"x\":1,\"y\":2,\"z\":3", "null", "{\"x\":1e999,\"y\":0,\"z\":0}"})
    EXPECT_FALSE(parse_move_parameter(bad)) << bad;
  EXPECT_EQ(sport_api_name(sport_api::kStopMove), "StopMove");
  EXPECT_EQ(sport_api_name(4242), "api 4242");
}

TEST(SportService, FollowsMoveWithALagBehindADeadTime) {
  SportService svc({.latency_s = 0.1, .tau_s = 0.15});
  auto call = [&](int64_t api, const std::string& p = "{}", bool noreply = false) {
    SportCall c;
    c.api_id = api;
    c.parameter = p;
    c.noreply = noreply;
    return c;
  };
  double t = 0;
  svc.velocity(t);
  // Move before a balance stand is ignored.
  EXPECT_FALSE(svc.on_call(call(sport_api::kMove, move_parameter({1, 0, 0}), true), t));
  EXPECT_EQ(svc.stats().moves_ignored, 1);
  EXPECT_EQ(svc.on_call(call(sport_api::kStandUp), t), 0);
  EXPECT_EQ(svc.on_call(call(sport_api::kBalanceStand), t), 0);
  EXPECT_EQ(svc.mode_code(), sport_mode_code::kBalanceStand);
  svc.on_call(call(sport_api::kMove, move_parameter({1.0, 0, 0.5}), true), t);
  EXPECT_EQ(svc.mode_code(), sport_mode_code::kLocomotion);
  SportVelocity v;
  for (; t < 0.099; t += 0.005) v = svc.velocity(t);
  EXPECT_NEAR(v.vx, 0.0, 1e-9) << "nothing before the dead time";
  for (; t < 0.1 + 0.15 - 1e-9; t += 0.005) v = svc.velocity(t);
  v = svc.velocity(0.25);
  EXPECT_NEAR(v.vx, 1.0 - std::exp(-1.0), 0.03) << "63 % one time constant after the dead time";
  EXPECT_NEAR(v.vyaw, 0.5 * (1.0 - std::exp(-1.0)), 0.02);
  for (t = 0.25; t < 1.5; t += 0.005) v = svc.velocity(t);
  EXPECT_NEAR(v.vx, 1.0, 1e-3);
  // StopMove: back to zero through the same lag; Damp: zero at once.
  svc.on_call(call(sport_api::kStopMove), t);
  v = svc.velocity(t + 0.05);
  EXPECT_NEAR(v.vx, 1.0, 1e-3);
  svc.on_call(call(sport_api::kDamp), t + 0.05);
  v = svc.velocity(t + 0.06);
  EXPECT_EQ(v.vx, 0.0);
  EXPECT_EQ(svc.mode_code(), sport_mode_code::kDamping);
  EXPECT_FALSE(svc.standing());
  EXPECT_EQ(svc.on_call(call(4242), t), kSportCodeUnknownApi);
  ASSERT_EQ(svc.received().size(), 7u);
  EXPECT_EQ(svc.received()[5].api_id, sport_api::kDamp);
}
