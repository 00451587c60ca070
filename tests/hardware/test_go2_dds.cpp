// The whole DDS path in one process, inside the network namespace wrapper
// with Cyclone restricted to `lo`: the robot port's CRC check, the bridge
// refusing to start without lowstate, a dry run that publishes nothing, and
// bridge + Go2SimPort playing a command sequence over real DDS and udpm://
// LCM (damping at start, stand-up, position targets mapped by name, frames
// with a corrupted CRC dropped, ROBOT_CMD cut -> damping).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "backend/comm/bus.h"
#include "hardware/go2/bridge.h"
#include "hardware/go2/crc.h"
#include "hardware/go2/dds_robot_port.h"
#include "hardware/go2/sim_port.h"
#include "tests/tools/netns.h"

using namespace s2c;
using namespace s2c::go2;
using Cmd = s2c_lcm::robot_cmd_t;

namespace {

const char* kUdpm = test::kUdpmUrl;
const DdsOptions kLo{"lo", 0};

bool wait_until(const std::function<bool()>& pred, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

bool is_damping(const JointCommand& c, double kd) {
  for (int i = 0; i < kJoints; ++i)
    if (c.kp[size_t(i)] != 0.0f || std::abs(c.kd[size_t(i)] - float(kd)) > 1e-5f) return false;
  return true;
}

// ROBOT_STATE as the test sees it on the bus.
struct StateLog {
  std::mutex mu;
  s2c_lcm::robot_state_t last{};
  int64_t count = 0;
  void add(const s2c_lcm::robot_state_t& m) {
    std::lock_guard<std::mutex> lock(mu);
    last = m;
    ++count;
  }
  s2c_lcm::robot_state_t get() {
    std::lock_guard<std::mutex> lock(mu);
    return last;
  }
  int64_t n() {
    std::lock_guard<std::mutex> lock(mu);
    return count;
  }
};

// Publishes `c` at 50 Hz for `seconds`, numbering it.
void send_for(comm::Bus& bus, Cmd c, double seconds, int64_t& seq) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  auto next = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < end) {
    c.seq = seq++;
    c.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                  std::chrono::system_clock::now().time_since_epoch())
                  .count();  // wall clock, as the console stamps it
    bus.publish(comm::channel::kRobotCmd, c);
    next += std::chrono::milliseconds(20);
    std::this_thread::sleep_until(next);
  }
}

Go2BridgeConfig quick_config() {
  Go2BridgeConfig c;
  c.stand_up_s = 1.0;
  c.sim_port.settle_s = 0.5;
  return c;
}

}  // namespace

TEST(Go2Dds, PortDropsFramesWithAWrongCrc) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  DdsRobotPort port(kLo);
  DdsParticipant me(kLo);
  DdsWriter<LowCmd> writer(me, lowcmd_descriptor(), kLowCmdTopic);
  ASSERT_TRUE(wait_until([&] { return writer.matched() >= 1; }, 5.0)) << "no DDS match on lo";

  JointCommand c;
  for (int i = 0; i < kJoints; ++i) {
    c.q[size_t(i)] = 0.05f * float(i);
    c.kp[size_t(i)] = 10.0f + float(i);
    c.kd[size_t(i)] = 1.0f;
  }
  LowCmd good;
  fill_lowcmd(c, JointMap::standard(), good);
  ASSERT_TRUE(writer.write(good));
  std::optional<JointCommand> got;
  ASSERT_TRUE(wait_until([&] { return (got = port.poll_command()).has_value(); }, 3.0));
  for (int i = 0; i < kJoints; ++i) {
    EXPECT_EQ(got->q[size_t(i)], c.q[size_t(i)]) << "joint " << i << " (model order)";
    EXPECT_EQ(got->kp[size_t(i)], c.kp[size_t(i)]);
  }
  EXPECT_EQ(port.stats().rejected_crc, 0);

  // The same frame with other gains but the old CRC: dropped and counted.
  LowCmd bad = good;
  for (int s = 0; s < kJoints; ++s) bad.motor_cmd[s].kp = 77.0f;
  ASSERT_FALSE(crc_ok(bad));
  ASSERT_TRUE(writer.write(bad));
  ASSERT_TRUE(wait_until([&] {
    if (port.poll_command()) ADD_FAILURE() << "a frame with a wrong CRC was passed on";
    return port.stats().rejected_crc == 1;
  }, 3.0));
  // Only the CRC word corrupted: dropped too.
  LowCmd flipped = good;
  flipped.crc ^= 0x00010000u;
  ASSERT_TRUE(writer.write(flipped));
  ASSERT_TRUE(wait_until([&] {
    if (port.poll_command()) ADD_FAILURE() << "a frame with a wrong CRC was passed on";
    return port.stats().rejected_crc == 2;
  }, 3.0));
  // Sealed again, the 77s arrive.
  seal(bad);
  ASSERT_TRUE(writer.write(bad));
  ASSERT_TRUE(wait_until([&] { return (got = port.poll_command()).has_value(); }, 3.0));
  EXPECT_EQ(got->kp[0], 77.0f);
  EXPECT_EQ(port.stats().frames_accepted, 2);
  EXPECT_EQ(port.stats().frames_received, 4);
}

TEST(Go2Dds, BridgeRefusesToStartWithoutLowstate) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  Go2BridgeConfig cfg;
  cfg.startup_wait_s = 0.3;
  comm::Bus bus("memq://");
  Go2BridgeOptions o;
  o.dds = kLo;
  Go2Bridge bridge(o, cfg, go2_model_limits({}, {}), bus);
  std::atomic<bool> stop{false};
  EXPECT_FALSE(bridge.wait_for_state(stop));
}

TEST(Go2Dds, BridgeDropsLowstateWithAWrongCrc) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  Go2BridgeConfig cfg;
  cfg.startup_wait_s = 0.6;
  comm::Bus bus("memq://");
  Go2BridgeOptions o;
  o.dds = kLo;
  Go2Bridge bridge(o, cfg, go2_model_limits({}, {}), bus);
  DdsParticipant robot(kLo);
  DdsWriter<LowState> writer(robot, lowstate_descriptor(), kLowStateTopic);
  ASSERT_TRUE(wait_until([&] { return writer.matched() >= 1; }, 5.0)) << "no DDS match on lo";
  RobotSample s;
  s.q[1] = 1.2f;
  LowState good;
  fill_lowstate(s, JointMap::standard(), good);
  LowState forged = good;
  forged.motor_state[1].q = 0.3f;  // changed after sealing
  std::atomic<bool> stop{false}, writing{true};
  std::atomic<const LowState*> frame{&forged};
  std::thread w([&] {
    while (writing) {
      writer.write(*frame.load());
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  EXPECT_FALSE(bridge.wait_for_state(stop)) << "started on frames with a wrong CRC";
  EXPECT_GT(bridge.report().core.lowstate_bad_crc, 10);
  EXPECT_GT(bridge.report().states_received, 10);
  frame = &good;
  EXPECT_TRUE(bridge.wait_for_state(stop));
  writing = false;
  w.join();
}

TEST(Go2Dds, DryRunPublishesNothing) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  Go2BridgeConfig cfg = quick_config();
  Go2SimPort port(kLo, cfg.sim_port, {}, {});
  std::atomic<bool> stop{false};
  std::thread pt([&] { port.run(stop); });
  comm::Bus bus("memq://");
  Go2BridgeOptions o;
  o.dds = kLo;
  o.dry_run = true;
  o.duration_s = 0.5;
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  {
    Go2Bridge bridge(o, cfg, go2_model_limits({}, {}), bus);
    ASSERT_TRUE(bridge.wait_for_state(stop));
    bridge.run(stop, out);
    EXPECT_EQ(bridge.report().frames_sent, 0);
    EXPECT_GT(bridge.report().frames_printed, 2);
    EXPECT_EQ(bridge.listeners(), 0);
  }
  stop = true;
  pt.join();
  EXPECT_EQ(port.stats().frames_received, 0) << "a dry run wrote rt/lowcmd";
  EXPECT_GT(port.stats().states_published, 0);
  std::rewind(out);
  std::string text;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, out)) > 0) text.append(buf, n);
  std::fclose(out);
  EXPECT_NE(text.find("NOT published"), std::string::npos) << text;
  EXPECT_NE(text.find("dry-run t="), std::string::npos) << text;
  EXPECT_NE(text.find("mode=damping"), std::string::npos) << text;
}

TEST(Go2Dds, BridgeAndSimGo2PlayACommandSequence) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  const Go2BridgeConfig cfg = quick_config();
  const Go2Limits limits = go2_model_limits({}, {});
  Go2SimPort port(kLo, cfg.sim_port, {}, {});
  std::atomic<bool> stop{false};
  std::thread pt([&] { port.run(stop); });

  comm::Bus console(kUdpm);  // the console's side of LCM
  StateLog states;
  console.subscribe<s2c_lcm::robot_state_t>(
      comm::channel::kRobotState,
      [&](const s2c_lcm::robot_state_t& m, const comm::MessageInfo&) { states.add(m); });
  console.start_receive_thread();
  comm::Bus bridge_bus(kUdpm);
  Go2BridgeOptions o;
  o.dds = kLo;
  Go2Bridge bridge(o, cfg, limits, bridge_bus);
  ASSERT_TRUE(bridge.wait_for_state(stop)) << "no rt/lowstate from the sim port";
  std::thread bt([&] { bridge.run(stop, nullptr); });
  auto finish = [&] {
    stop = true;
    bt.join();
    pt.join();
  };

  // 1. Before any ROBOT_CMD the robot receives damping, and ROBOT_STATE says so.
  ASSERT_TRUE(wait_until([&] { return port.commanded(); }, 5.0)) << "no rt/lowcmd reached the port";
  EXPECT_TRUE(is_damping(port.applied(), cfg.damping_kd));
  ASSERT_TRUE(wait_until([&] { return states.n() > 10; }, 5.0)) << "no ROBOT_STATE on LCM";
  EXPECT_EQ(states.get().mode, 1);
  const double lying = port.trunk_height();
  EXPECT_LT(lying, 0.2) << "the passive sim Go2 should be lying";

  // 2. Stand up.
  int64_t seq = 0;
  Cmd stand{};
  stand.mode = Cmd::MODE_STAND_UP;
  send_for(console, stand, cfg.stand_up_s + 0.8, seq);
  EXPECT_EQ(bridge.report().mode, BridgeMode::stand_hold);
  EXPECT_GT(port.trunk_height(), 0.25) << "stood up from " << lying;
  EXPECT_EQ(states.get().mode, 0);
  for (int i = 0; i < kJoints; ++i)
    EXPECT_NEAR(port.applied().q[size_t(i)], cfg.stand_pose[size_t(i % 3)], 1e-5);

  // 3. Position targets, different per leg: hips splayed outward (left +,
  //    right -). A joint-order mistake would flip the signs.
  Cmd pos{};
  pos.mode = Cmd::MODE_POSITION;
  for (int i = 0; i < kJoints; ++i) {
    const int leg = i / 3;
    const bool left = leg == 0 || leg == 2;
    pos.q[i] = float(cfg.stand_pose[size_t(i % 3)]);
    if (i % 3 == 0) pos.q[i] = left ? 0.2f : -0.2f;
    if (i % 3 == 1) pos.q[i] += 0.02f * float(leg);  // thighs differ too
    pos.kp[i] = 50.0f;
    pos.kd[i] = 3.0f;
  }
  send_for(console, pos, 0.8, seq);
  EXPECT_EQ(bridge.report().mode, BridgeMode::position);
  const JointCommand applied = port.applied();
  for (int i = 0; i < kJoints; ++i) {
    EXPECT_NEAR(applied.q[size_t(i)], pos.q[i], 1e-5) << "joint " << i << " (model order)";
    EXPECT_FLOAT_EQ(applied.kp[size_t(i)], 50.0f);
  }
  const auto st = states.get();
  EXPECT_GT(st.q[0], 0.05) << "FL hip";
  EXPECT_LT(st.q[3], -0.05) << "FR hip";
  EXPECT_GT(st.q[6], 0.05) << "RL hip";
  EXPECT_LT(st.q[9], -0.05) << "RR hip";

  // 4. A second writer injects frames with a corrupted CRC while the bridge
  //    streams: the port drops every one and keeps the bridge's.
  {
    DdsParticipant rogue(kLo);
    DdsWriter<LowCmd> w(rogue, lowcmd_descriptor(), kLowCmdTopic);
    ASSERT_TRUE(wait_until([&] { return w.matched() >= 1; }, 5.0));
    JointCommand evil = applied;
    evil.kp.fill(77.0f);
    LowCmd f;
    fill_lowcmd(evil, JointMap::standard(), f);
    f.crc ^= 0xFFu;
    const int64_t rejected0 = port.stats().rejected_crc, accepted0 = port.stats().frames_accepted;
    std::thread keep([&] { send_for(console, pos, 0.6, seq); });
    for (int k = 0; k < 20; ++k) {
      w.write(f);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      EXPECT_NE(port.applied().kp[0], 77.0f) << "a corrupted frame was applied";
    }
    keep.join();
    EXPECT_EQ(bridge.report().mode, BridgeMode::position);
    EXPECT_GE(port.stats().rejected_crc - rejected0, 20);
    EXPECT_GT(port.stats().frames_accepted - accepted0, 50) << "the bridge's frames still arrive";
  }

  // 5. Cut ROBOT_CMD: the bridge damps on its own within cmd_timeout_s, and
  //    the damping frames reach the robot.
  ASSERT_TRUE(wait_until([&] { return is_damping(port.applied(), cfg.damping_kd); },
                         cfg.cmd_timeout_s + 1.0))
      << "no damping at the robot after ROBOT_CMD stopped";
  const BridgeReport r = bridge.report();
  EXPECT_EQ(r.mode, BridgeMode::damping);
  EXPECT_EQ(r.cause, DampingCause::cmd_timeout);
  EXPECT_EQ(r.core.cmd_timeouts, 1);
  EXPECT_EQ(r.core.refused(), 0);
  EXPECT_TRUE(wait_until([&] { return states.get().mode == 1; }, 1.0));
  EXPECT_EQ(r.write_failures, 0);
  finish();
  EXPECT_EQ(port.stats().rejected_crc, 20) << "only the rogue frames were dropped";
}
