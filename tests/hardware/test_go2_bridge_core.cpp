// The driver's logic with an injected clock: nothing before the first
// lowstate, damping by default, stand-up / sit-down sequences, hold and
// interpolation, the command and state watchdogs, the stop latch, and the
// limits (soft position limits, torque, gains).
#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <optional>

#include "backend/base/error.h"
#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "hardware/go2/bridge_core.h"
#include "hardware/go2/crc.h"
#include "hardware/go2/frames.h"

using namespace s2c::go2;
using Cmd = s2c_lcm::robot_cmd_t;

namespace {

constexpr int64_t kMs = 1000;

const Go2Limits& model_limits() {
  static const Go2Limits L = go2_model_limits(s2c::sim::SimConfig{}, s2c::game::Rules{});
  return L;
}

// Every command gets a new, larger seq (the driver refuses motion commands
// whose seq is not newer than the last accepted one).
int64_t next_seq() {
  static int64_t seq = 0;
  return ++seq;
}

Cmd command(int8_t mode) {
  Cmd c{};
  c.mode = mode;
  c.seq = next_seq();
  return c;
}

// A lying Go2: legs folded (inside the soft limits).
Joints lying() {
  Joints q{};
  for (int i = 0; i < 12; ++i) q[size_t(i)] = i % 3 == 0 ? 0.0f : (i % 3 == 1 ? 1.2f : -2.5f);
  return q;
}

// Drives a core on a 2 ms clock, sending `cmd` every 20 ms when given. The
// "robot" tracks perfectly while `follow` is set (the measured pose becomes
// each frame's target); otherwise the measured pose stays where it is.
struct Harness {
  Go2BridgeConfig cfg;
  Go2BridgeCore core;
  int64_t now = 0;
  bool follow = true;
  Joints q = lying(), dq{};
  std::optional<JointCommand> last;
  explicit Harness(Go2BridgeConfig c = {}) : cfg(c), core(c, model_limits()) {}
  // Runs for `seconds`; the first command goes out at the current time.
  void run(double seconds, const std::optional<Cmd>& cmd = std::nullopt, bool state = true) {
    const int64_t end = now + int64_t(std::llround(seconds * 1e6));
    int64_t next_cmd = now;
    while (now < end) {
      if (state) core.on_state(q, dq, now);
      if (cmd && now >= next_cmd) {
        Cmd c = *cmd;
        c.seq = next_seq();
        core.on_command(c, now);
        next_cmd += 20 * kMs;
      }
      last = core.tick(now);
      if (follow && last) q = last->q;
      now += 2 * kMs;
    }
  }
  Cmd position(const Joints& target, float kp = 40, float kd = 2) const {
    Cmd c = command(Cmd::MODE_POSITION);
    for (int i = 0; i < 12; ++i) {
      c.q[i] = target[size_t(i)];
      c.kp[i] = kp;
      c.kd[i] = kd;
    }
    return c;
  }
  Joints stand() const {
    Joints s{};
    for (int i = 0; i < 12; ++i) s[size_t(i)] = float(cfg.stand_pose[size_t(i % 3)]);
    return s;
  }
  // Stand up completely (stand_up_s plus a margin); from then on the
  // measured pose stays at the stand pose.
  void stand_up() {
    run(cfg.stand_up_s + 0.1, command(Cmd::MODE_STAND_UP));
    q = stand();
    follow = false;
  }
};

void expect_damping(const JointCommand& f, double kd, const Joints& q) {
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(f.kp[size_t(i)], 0.0f) << "joint " << i;
    EXPECT_FLOAT_EQ(f.kd[size_t(i)], float(kd)) << "joint " << i;
    EXPECT_EQ(f.tau[size_t(i)], 0.0f);
    EXPECT_EQ(f.dq[size_t(i)], 0.0f);
    EXPECT_FLOAT_EQ(f.q[size_t(i)], q[size_t(i)]);
  }
}

}  // namespace

TEST(Go2BridgeCore, NothingBeforeTheFirstLowstate) {
  Harness h;
  EXPECT_FALSE(h.core.tick(0).has_value());
  EXPECT_FALSE(h.core.on_command(command(Cmd::MODE_STAND_UP), 0)) << "no state: no motion";
  h.core.on_state(h.q, h.dq, 2 * kMs);
  EXPECT_TRUE(h.core.tick(2 * kMs).has_value());
}

TEST(Go2BridgeCore, StartsInDamping) {
  Harness h;
  h.run(0.5);
  ASSERT_TRUE(h.last);
  EXPECT_EQ(h.core.mode(), BridgeMode::damping);
  EXPECT_EQ(h.core.damping_cause(), DampingCause::startup);
  EXPECT_EQ(h.core.robot_state_mode(), 1);
  expect_damping(*h.last, 5.0, h.q);
}

TEST(Go2BridgeCore, PositionRefusedUntilStood) {
  Harness h;
  h.run(0.1);
  EXPECT_FALSE(h.core.on_command(h.position(h.stand()), h.now));
  EXPECT_EQ(h.core.stats().refused_not_standing, 1);
  EXPECT_EQ(h.core.mode(), BridgeMode::damping);
  // Without the requirement, the same command is obeyed at once.
  Go2BridgeConfig c;
  c.position_requires_stand = false;
  Harness free(c);
  free.run(0.1);
  EXPECT_TRUE(free.core.on_command(free.position(free.stand()), free.now));
  EXPECT_EQ(free.core.mode(), BridgeMode::position);
}

TEST(Go2BridgeCore, StandUpRampsPoseAndGains) {
  Harness h;
  h.run(0.1);
  const Joints from = h.q;
  const Joints to = h.stand();
  const int64_t t0 = h.now;
  ASSERT_TRUE(h.core.on_command(command(Cmd::MODE_STAND_UP), t0));
  // Halfway (commands keep coming so no watchdog trips).
  h.run(h.cfg.stand_up_s / 2, command(Cmd::MODE_STAND_UP));
  auto mid = h.core.tick(t0 + int64_t(h.cfg.stand_up_s / 2 * 1e6));
  ASSERT_TRUE(mid);
  EXPECT_EQ(h.core.mode(), BridgeMode::stand_up);
  EXPECT_FALSE(h.core.standing());
  for (int i = 0; i < 12; ++i) {
    EXPECT_NEAR(mid->q[size_t(i)], 0.5 * (from[size_t(i)] + to[size_t(i)]), 1e-4) << i;
    EXPECT_NEAR(mid->kp[size_t(i)], 0.5 * (h.cfg.stand_kp_start + h.cfg.stand_kp), 1e-3);
    EXPECT_FLOAT_EQ(mid->kd[size_t(i)], float(h.cfg.stand_kd));
  }
  // Repeats of MODE_STAND_UP did not restart it: done at t0 + stand_up_s.
  h.run(h.cfg.stand_up_s / 2 + 0.01, command(Cmd::MODE_STAND_UP));
  EXPECT_EQ(h.core.mode(), BridgeMode::stand_hold);
  EXPECT_TRUE(h.core.standing());
  EXPECT_EQ(h.core.robot_state_mode(), 0);
  for (int i = 0; i < 12; ++i) {
    EXPECT_FLOAT_EQ(h.last->q[size_t(i)], to[size_t(i)]);
    EXPECT_FLOAT_EQ(h.last->kp[size_t(i)], float(h.cfg.stand_kp));
  }
}

TEST(Go2BridgeCore, InterpolatesToANewTargetThenHolds) {
  Harness h;
  h.stand_up();
  Joints target = h.stand();
  target[1] += 0.1f;  // FL thigh
  target[11] -= 0.1f; // RR calf
  const int64_t t0 = h.now;
  ASSERT_TRUE(h.core.on_command(h.position(target), t0));
  auto half = h.core.tick(t0 + 10 * kMs);  // interp_s = 0.02
  ASSERT_TRUE(half);
  EXPECT_NEAR(half->q[1], h.stand()[1] + 0.05, 1e-5);
  EXPECT_NEAR(half->q[11], h.stand()[11] - 0.05, 1e-5);
  EXPECT_FLOAT_EQ(half->kp[1], 40.0f);
  auto done = h.core.tick(t0 + 20 * kMs);
  EXPECT_FLOAT_EQ(done->q[1], target[1]);
  // No new command but within the timeout: the target is held.
  h.core.on_state(h.q, h.dq, t0 + 148 * kMs);
  auto held = h.core.tick(t0 + 150 * kMs);
  EXPECT_EQ(h.core.mode(), BridgeMode::position);
  EXPECT_FLOAT_EQ(held->q[1], target[1]);
  EXPECT_FLOAT_EQ(held->q[11], target[11]);
}

TEST(Go2BridgeCore, HoldModeJumpsAtOnce) {
  Go2BridgeConfig c;
  c.interpolate = false;
  Harness h(c);
  h.stand_up();
  Joints target = h.stand();
  target[4] += 0.2f;
  ASSERT_TRUE(h.core.on_command(h.position(target), h.now));
  auto f = h.core.tick(h.now);
  EXPECT_FLOAT_EQ(f->q[4], target[4]);
}

TEST(Go2BridgeCore, CommandWatchdogDampsWithinTheTimeout) {
  Harness h;
  h.stand_up();
  Cmd pos = h.position(h.stand());
  h.run(0.2, pos);
  const int64_t last_cmd = h.now - 20 * kMs;  // run() sent its last command one period ago
  ASSERT_EQ(h.core.mode(), BridgeMode::position);
  const int64_t timeout = int64_t(h.cfg.cmd_timeout_s * 1e6);
  // Just inside the timeout: still obeying.
  h.core.on_state(h.q, h.dq, last_cmd + timeout - 2 * kMs);
  h.core.tick(last_cmd + timeout - 2 * kMs);
  EXPECT_EQ(h.core.mode(), BridgeMode::position);
  // Just past it: damping, with the cause recorded.
  h.core.on_state(h.q, h.dq, last_cmd + timeout + 2 * kMs);
  auto f = h.core.tick(last_cmd + timeout + 2 * kMs);
  EXPECT_EQ(h.core.mode(), BridgeMode::damping);
  EXPECT_EQ(h.core.damping_cause(), DampingCause::cmd_timeout);
  EXPECT_EQ(h.core.stats().cmd_timeouts, 1);
  expect_damping(*f, h.cfg.damping_kd, h.q);
  // Commands resuming do not bring the robot back without a new stand-up.
  EXPECT_FALSE(h.core.on_command(pos, last_cmd + timeout + 4 * kMs));
  EXPECT_FALSE(h.core.standing());
}

TEST(Go2BridgeCore, StateWatchdogDamps) {
  Harness h;
  h.stand_up();
  h.run(0.05, h.position(h.stand()));
  ASSERT_EQ(h.core.mode(), BridgeMode::position);
  h.run(h.cfg.state_timeout_s + 0.02, h.position(h.stand()), /*state=*/false);
  EXPECT_EQ(h.core.mode(), BridgeMode::damping);
  EXPECT_EQ(h.core.damping_cause(), DampingCause::state_timeout);
  EXPECT_EQ(h.core.stats().state_timeouts, 1);
  // While the state is stale, motion requests are refused.
  EXPECT_FALSE(h.core.on_command(command(Cmd::MODE_STAND_UP), h.now));
  EXPECT_GE(h.core.stats().refused_no_state, 1);
}

TEST(Go2BridgeCore, TargetsClampedToSoftLimits) {
  Harness h;
  h.stand_up();
  const Go2Limits& L = h.core.limits();
  Joints target = h.stand();
  target[2] = 0.0f;   // FL calf: range ends at -0.838, soft limit inside that
  target[0] = -3.0f;  // FL hip: below -1.047
  // kp 1: the torque limit leaves the soft limits to act.
  ASSERT_TRUE(h.core.on_command(h.position(target, 1.0f), h.now));
  auto f = h.core.tick(h.now + 30 * kMs);
  EXPECT_FLOAT_EQ(f->q[2], float(L.q_hi[2]));
  EXPECT_FLOAT_EQ(f->q[0], float(L.q_lo[0]));
  EXPECT_LT(L.q_hi[2], -0.838) << "soft limit lies inside the joint range";
  EXPECT_GE(h.core.stats().clamped_q, 1);
}

TEST(Go2BridgeCore, TorqueAndGainLimits) {
  Harness h;
  h.stand_up();
  Cmd c = h.position(h.stand(), 60.0f);
  c.q[0] = h.stand()[0] + 1.0f;  // FL hip, 1 rad away: 60 N m wanted, 23.7 allowed
  c.q[3] = h.stand()[3] - 1.0f;  // FR hip, the other way, with 10 N m feed-forward
  c.tau_ff[3] = 10.0f;
  c.kp[6] = 1000.0f;             // RL hip: gain limit
  c.kd[7] = 100.0f;
  c.dq[8] = 500.0f;
  c.tau_ff[8] = 1000.0f;
  ASSERT_TRUE(h.core.on_command(c, h.now));
  auto f = h.core.tick(h.now + 30 * kMs);
  const double hip = h.core.limits().tau_max[0];
  EXPECT_NEAR(hip, 23.7, 1e-6);
  EXPECT_NEAR(f->q[0], h.stand()[0] + hip / 60.0, 1e-5);
  EXPECT_NEAR(f->q[3], h.stand()[3] + (-hip - 10.0) / 60.0, 1e-5);
  EXPECT_FLOAT_EQ(f->kp[6], float(h.cfg.kp_max));
  EXPECT_FLOAT_EQ(f->kd[7], float(h.cfg.kd_max));
  EXPECT_FLOAT_EQ(f->dq[8], float(h.cfg.dq_max));
  EXPECT_NEAR(f->tau[8], h.core.limits().tau_max[8], 1e-4);  // calf: 45.4
  EXPECT_GE(h.core.stats().clamped_other, 1);
  // A tighter configured torque limit wins over the model's.
  Go2BridgeConfig tight;
  tight.tau_max = {5, 5, 5};
  Go2BridgeCore core(tight, model_limits());
  EXPECT_NEAR(core.limits().tau_max[2], 5.0, 1e-9);
}

TEST(Go2BridgeCore, InvalidCommandsRefused) {
  Harness h;
  h.stand_up();
  Cmd c = h.position(h.stand());
  c.q[5] = std::nanf("");
  EXPECT_FALSE(h.core.on_command(c, h.now));
  Cmd m = command(9);
  EXPECT_FALSE(h.core.on_command(m, h.now));
  EXPECT_EQ(h.core.stats().refused_invalid, 2);
  EXPECT_EQ(h.core.mode(), BridgeMode::stand_hold);
}

TEST(Go2BridgeCore, StopLatchesUntilStandOrSit) {
  Harness h;
  h.stand_up();
  ASSERT_TRUE(h.core.on_command(command(Cmd::MODE_STOP), h.now));
  auto f = h.core.tick(h.now);
  EXPECT_EQ(h.core.mode(), BridgeMode::stopped);
  EXPECT_EQ(h.core.robot_state_mode(), 2);
  expect_damping(*f, h.cfg.damping_kd, h.q);
  EXPECT_FALSE(h.core.on_command(h.position(h.stand()), h.now));
  EXPECT_EQ(h.core.stats().refused_stopped, 1);
  EXPECT_TRUE(h.core.on_command(command(Cmd::MODE_DAMPING), h.now));
  EXPECT_EQ(h.core.mode(), BridgeMode::stopped) << "MODE_DAMPING does not release the latch";
  // Stopped is not watched by the command watchdog: it stays stopped.
  h.run(1.0);
  EXPECT_EQ(h.core.mode(), BridgeMode::stopped);
  EXPECT_TRUE(h.core.on_command(command(Cmd::MODE_STAND_UP), h.now));
  EXPECT_EQ(h.core.mode(), BridgeMode::stand_up);
}

TEST(Go2BridgeCore, SitDownSequence) {
  Harness h;
  h.stand_up();
  ASSERT_TRUE(h.core.standing());
  h.run(h.cfg.sit_down_s + 0.1, command(Cmd::MODE_SIT_DOWN));
  EXPECT_EQ(h.core.mode(), BridgeMode::sit_hold);
  EXPECT_FALSE(h.core.standing());
  for (int i = 0; i < 12; ++i) {
    EXPECT_FLOAT_EQ(h.last->q[size_t(i)], float(h.cfg.sit_pose[size_t(i % 3)]));
    EXPECT_FLOAT_EQ(h.last->kp[size_t(i)], float(h.cfg.sit_kp));
  }
  EXPECT_FALSE(h.core.on_command(h.position(h.stand()), h.now)) << "sitting is not standing";
}

TEST(Go2BridgeCore, ShutdownDampsAndIgnoresCommands) {
  Harness h;
  h.stand_up();
  h.core.shutdown();
  auto f = h.core.tick(h.now);
  EXPECT_EQ(h.core.damping_cause(), DampingCause::shutdown);
  expect_damping(*f, h.cfg.damping_kd, h.q);
  EXPECT_FALSE(h.core.on_command(command(Cmd::MODE_STAND_UP), h.now));
}

TEST(Go2BridgeCore, ConfigThatDoesNotFitIsInputError) {
  Go2BridgeConfig c;
  c.stand_kp = 100;  // above kp_max 80
  EXPECT_THROW(Go2BridgeCore(c, model_limits()), s2c::InputError);
  Go2BridgeConfig d;
  d.sit_pose = {0, 1};
  try {
    Go2BridgeCore core(d, model_limits());
    FAIL() << "two values accepted";
  } catch (const s2c::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("go2_bridge.sit_pose"), std::string::npos) << e.what();
  }
}

TEST(Go2Limits, ReadFromTheModel) {
  const Go2Limits& L = model_limits();
  // FL calf: MJCF range [-2.723, -0.838] shrunk by soft_limit 0.95 about its middle.
  const double mid = 0.5 * (-2.723 - 0.838), half = 0.5 * (2.723 - 0.838) * 0.95;
  EXPECT_NEAR(L.q_lo[2], mid - half, 1e-9);
  EXPECT_NEAR(L.q_hi[2], mid + half, 1e-9);
  EXPECT_NEAR(L.tau_max[2], 45.4, 1e-9);
  EXPECT_NEAR(L.tau_max[0], 23.7, 1e-9);
  EXPECT_NEAR(L.tau_max[10], 23.7, 1e-9);  // RR thigh
  // Rear thighs have their own range: [-0.524, 4.538].
  EXPECT_NEAR(L.q_hi[7], 0.5 * (4.538 - 0.524) + 0.5 * (4.538 + 0.524) * 0.95, 1e-9);
}

// ---------------------------------------------------------------- hostile input (issue 12 item 11)

namespace {
LowState sealed_lowstate(const Joints& q) {
  RobotSample s;
  s.q = q;
  LowState f;
  fill_lowstate(s, JointMap::standard(), f);
  return f;
}
}  // namespace

TEST(Go2BridgeCoreHostile, LowstateWithABadCrcOrHeadIsDroppedAndCounted) {
  Harness h;
  Joints q = lying();
  LowState bad_crc = sealed_lowstate(q);
  bad_crc.crc ^= 1u;
  EXPECT_FALSE(h.core.on_lowstate(bad_crc, 0));
  EXPECT_FALSE(h.core.has_state()) << "a frame with a wrong CRC counted as a state";
  EXPECT_FALSE(h.core.tick(0).has_value());
  LowState bad_head = sealed_lowstate(q);
  bad_head.head[1] = 0x00;
  seal(bad_head);  // a valid CRC does not make a bad head good
  EXPECT_FALSE(h.core.on_lowstate(bad_head, 0));
  // A frame corrupted after sealing (a joint changed): CRC mismatch.
  LowState flipped = sealed_lowstate(q);
  flipped.motor_state[4].q += 0.5f;
  EXPECT_FALSE(h.core.on_lowstate(flipped, 0));
  EXPECT_EQ(h.core.stats().lowstate_bad_crc, 2);
  EXPECT_EQ(h.core.stats().lowstate_bad_header, 1);
  EXPECT_EQ(h.core.stats().lowstate_dropped(), 3);
  EXPECT_FALSE(h.core.has_state());

  // A good frame is taken; later bad ones change neither the measured pose
  // nor the state watchdog's clock.
  ASSERT_TRUE(h.core.on_lowstate(sealed_lowstate(q), 0));
  auto f = h.core.tick(0);
  ASSERT_TRUE(f.has_value());
  expect_damping(*f, h.cfg.damping_kd, q);
  Joints moved = q;
  moved[1] += 0.3f;
  LowState forged = sealed_lowstate(moved);
  forged.crc = 0;
  for (int k = 1; k <= 60; ++k) EXPECT_FALSE(h.core.on_lowstate(forged, k * 2 * kMs));
  EXPECT_EQ(h.core.stats().lowstate_bad_crc, 62);
  f = h.core.tick(120 * kMs);
  expect_damping(*f, h.cfg.damping_kd, q);  // still the last good pose
  // Motion needs a fresh state: the dropped frames did not refresh it.
  EXPECT_FALSE(h.core.on_command(command(Cmd::MODE_STAND_UP), 120 * kMs));
  EXPECT_EQ(h.core.stats().refused_no_state, 1);

  // Non-finite joints are counted too.
  LowState nan_frame = sealed_lowstate(q);
  nan_frame.motor_state[0].q = std::nanf("");
  seal(nan_frame);
  EXPECT_FALSE(h.core.on_lowstate(nan_frame, 122 * kMs));
  EXPECT_EQ(h.core.stats().lowstate_nonfinite, 1);

  // check_lowstate: false accepts unsealed frames (a simulator that does not seal).
  Go2BridgeConfig lax;
  lax.check_lowstate = false;
  Harness l(lax);
  EXPECT_TRUE(l.core.on_lowstate(forged, 0));
  EXPECT_EQ(l.core.stats().lowstate_dropped(), 0);
}

TEST(Go2BridgeCoreHostile, ReplayedAndOutOfOrderCommandsAreRefused) {
  Harness h;
  h.stand_up();
  Joints target = h.stand();
  target[1] += 0.1f;
  Cmd c = h.position(target);
  ASSERT_TRUE(h.core.on_command(c, h.now));
  EXPECT_EQ(h.core.stats().last_seq, c.seq);
  // The same seq again (a replay), and an older one: refused, counted.
  EXPECT_FALSE(h.core.on_command(c, h.now + 2 * kMs));
  Cmd older = h.position(h.stand());
  older.seq = c.seq - 5;
  EXPECT_FALSE(h.core.on_command(older, h.now + 4 * kMs));
  EXPECT_EQ(h.core.stats().refused_out_of_order, 2);
  EXPECT_EQ(h.core.stats().last_seq, c.seq);
  // The driver keeps the last accepted target.
  auto f = h.core.tick(h.now + 40 * kMs);
  EXPECT_FLOAT_EQ(f->q[1], target[1]);
  // A newer seq is obeyed.
  Cmd next = h.position(h.stand());
  ASSERT_GT(next.seq, c.seq);
  EXPECT_TRUE(h.core.on_command(next, h.now + 6 * kMs));
  // Damping with an old seq is still obeyed (it only makes the robot safer)
  // and does not move last_seq back.
  Cmd damp = command(Cmd::MODE_DAMPING);
  damp.seq = 1;
  EXPECT_TRUE(h.core.on_command(damp, h.now + 8 * kMs));
  EXPECT_EQ(h.core.mode(), BridgeMode::damping);
  EXPECT_EQ(h.core.stats().last_seq, next.seq);

  // A console restarted after a silence longer than cmd_timeout_s starts its
  // seq again: accepted.
  Harness r;
  r.stand_up();
  const int64_t t = r.now + int64_t(r.cfg.cmd_timeout_s * 1e6) + 10 * kMs;
  r.core.on_state(r.q, r.dq, t);
  Cmd restart = command(Cmd::MODE_STAND_UP);
  restart.seq = 1;
  EXPECT_TRUE(r.core.on_command(restart, t));
  EXPECT_EQ(r.core.stats().last_seq, 1);
}

TEST(Go2BridgeCoreHostile, StaleOrFutureUtimeIsRefused) {
  Harness h;
  h.stand_up();
  const int64_t wall = 1'700'000'000'000'000;  // us since the epoch
  Joints target = h.stand();
  target[2] -= 0.1f;
  Cmd ok = h.position(target);
  ok.utime = wall - 50 * kMs;
  ASSERT_TRUE(h.core.on_command(ok, h.now, wall));
  Cmd stale = h.position(h.stand());
  stale.utime = wall - int64_t(h.cfg.cmd_max_age_s * 1e6) - kMs;
  EXPECT_FALSE(h.core.on_command(stale, h.now + 2 * kMs, wall));
  Cmd future = h.position(h.stand());
  future.utime = wall + int64_t(h.cfg.cmd_max_future_s * 1e6) + kMs;
  EXPECT_FALSE(h.core.on_command(future, h.now + 4 * kMs, wall));
  // Extreme values do not overflow into acceptance.
  Cmd ancient = h.position(h.stand());
  ancient.utime = INT64_MIN;
  EXPECT_FALSE(h.core.on_command(ancient, h.now + 6 * kMs, wall));
  Cmd far = h.position(h.stand());
  far.utime = INT64_MAX;
  EXPECT_FALSE(h.core.on_command(far, h.now + 8 * kMs, wall));
  EXPECT_EQ(h.core.stats().refused_stale, 4);
  EXPECT_EQ(h.core.stats().last_seq, ok.seq) << "refused commands do not move last_seq";
  // The last accepted target is still what the driver holds.
  auto f = h.core.tick(h.now + 40 * kMs);
  EXPECT_FLOAT_EQ(f->q[2], target[2]);
  // A stale stop still stops.
  Cmd stop = command(Cmd::MODE_STOP);
  stop.utime = 0;
  EXPECT_TRUE(h.core.on_command(stop, h.now + 10 * kMs, wall));
  EXPECT_EQ(h.core.mode(), BridgeMode::stopped);
}
