// Sport mode end to end over real DDS, inside the network namespace wrapper
// (Cyclone restricted to `lo`): the console side's ROBOT_CMD (planar
// velocity, as sim::planar_command writes it) -> SportBridge -> rt/api/sport/
// request -> the twin's sport service (`s2c twin --dds --sport` in-process)
// -> the planar body moves -> rt/sportmodestate -> bridge -> ROBOT_STATE;
// and the safety path: a silent console (watchdog), a stale command and an
// e-stop each end with StopMove then Damp as the twin receives them.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <mutex>
#include <thread>

#include "app/config.h"
#include "backend/comm/bus.h"
#include "hardware/go2/sport_bridge.h"
#include "hardware/twin/twin.h"
#include "tests/tools/netns.h"

using namespace s2c;
using namespace s2c::go2;
using Cmd = s2c_lcm::robot_cmd_t;

namespace {

bool wait_until(const std::function<bool()>& pred, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

int64_t wall_now() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

struct StateLog {
  std::mutex mu;
  s2c_lcm::robot_state_t last{};
  int64_t n = 0;
  s2c_lcm::robot_state_t get() {
    std::lock_guard<std::mutex> l(mu);
    return last;
  }
  int64_t count() {
    std::lock_guard<std::mutex> l(mu);
    return n;
  }
};

// The twin (sport service) and the bridge in one process: one LCM bus
// (memq://: the LCM side is not what is tested here), DDS on lo.
struct SportRig {
  app::Config c;
  comm::Bus bus{"memq://"};
  std::unique_ptr<twin::Twin> tw;
  std::unique_ptr<SportBridge> bridge;
  std::atomic<bool> stop{false};
  std::thread bridge_thread;
  StateLog states;
  int64_t seq = 1;

  explicit SportRig(const std::string& body = "planar") {
    c.console.robot = "planar";
    c.go2_bridge.sport.stand_up_s = 0.5;
    c.go2_bridge.sport.damp_delay_s = 0.1;
    twin::TwinSetup t;
    t.twin = c.twin;
    t.twin.human = "keyboard";  // the human stands still
    t.twin.sport_body = body;   // planar: the exact first-order response the checks below assume
    t.rules = c.game;
    t.sim = c.sim;
    t.robot = "planar";
    t.go2_bridge = c.go2_bridge;
    t.dds = true;
    t.sport = true;
    t.dds_options = {"lo", 0};
    tw = std::make_unique<twin::Twin>(t, bus);
    tw->start();
    Go2BridgeOptions bo;
    bo.dds = {"lo", 0};
    bridge = std::make_unique<SportBridge>(bo, c.go2_bridge, bus);
    bus.subscribe<s2c_lcm::robot_state_t>(comm::channel::kRobotState,
                                          [this](const s2c_lcm::robot_state_t& m, const comm::MessageInfo&) {
                                            std::lock_guard<std::mutex> l(states.mu);
                                            states.last = m;
                                            ++states.n;
                                            return true;
                                          });
  }
  ~SportRig() {
    stop.store(true);
    if (bridge_thread.joinable()) bridge_thread.join();
    bridge.reset();
    tw->stop();
  }
  bool start() {
    if (!bridge->wait_for_state(stop)) return false;
    bridge_thread = std::thread([this] { bridge->run(stop, nullptr); });
    return true;
  }
  // The console's velocity command at 50 Hz for `seconds` (utime `age_us` old).
  void send(double vx, double vy, double wz, double seconds, int8_t mode = Cmd::MODE_VELOCITY,
            int64_t age_us = 0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    auto next = std::chrono::steady_clock::now();
    do {
      Cmd m{};
      m.mode = mode;
      m.seq = seq++;
      m.utime = wall_now() - age_us;
      m.dq[0] = float(vx);
      m.dq[1] = float(vy);
      m.dq[2] = float(wz);
      bus.publish(comm::channel::kRobotCmd, m);
      next += std::chrono::milliseconds(20);
      std::this_thread::sleep_until(next);
    } while (std::chrono::steady_clock::now() < end);
  }
  std::vector<int64_t> apis_since(size_t from) const {
    std::vector<int64_t> a;
    auto calls = tw->sport_calls();
    for (size_t i = from; i < calls.size(); ++i) a.push_back(calls[i].api_id);
    return a;
  }
  size_t calls() const { return tw->sport_calls().size(); }
  // Stands the robot up with zero velocity (the planar console when idle or armed).
  bool stand() {
    send(0, 0, 0, 0.8);
    return tw->robot_mode() == "sport 1";
  }
};

std::vector<int64_t> without_moves(const std::vector<int64_t>& a) {
  std::vector<int64_t> r;
  for (auto x : a)
    if (x != sport_api::kMove) r.push_back(x);
  return r;
}

const std::vector<int64_t> kStopThenDamp = {sport_api::kStopMove, sport_api::kDamp};

}  // namespace

TEST(SportDds, VelocityCommandsMoveTheTwinAndComeBackAsState) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  SportRig r;
  ASSERT_TRUE(r.start()) << "no rt/sportmodestate on lo";
  ASSERT_TRUE(wait_until([&] { return r.states.count() > 5; }, 5.0)) << "no ROBOT_STATE";
  EXPECT_TRUE(r.calls() == 0) << "nothing is sent before the console commands";

  ASSERT_TRUE(r.stand()) << r.tw->robot_mode();
  // StandUp, BalanceStand, then zero Moves (the console keeps sending zeros).
  EXPECT_EQ(without_moves(r.apis_since(0)),
            (std::vector<int64_t>{sport_api::kStandUp, sport_api::kBalanceStand}));
  EXPECT_EQ(r.apis_since(0)[0], sport_api::kStandUp);
  const auto x0 = r.tw->robot_truth().pos;
  const double yaw0 = r.tw->robot_truth().yaw;

  // Forward 0.8 m/s and a slow turn for 2 s.
  r.send(0.8, 0.0, 0.3, 2.0);
  const auto st = r.states.get();
  EXPECT_NEAR(st.dq[0], 0.8, 0.15) << "body-frame forward velocity in ROBOT_STATE";
  EXPECT_NEAR(st.dq[2], 0.3, 0.1) << "yaw rate";
  EXPECT_NEAR(st.gyroscope[2], 0.3, 0.1);
  EXPECT_EQ(st.mode, 0);
  const auto x1 = r.tw->robot_truth().pos;
  const double moved = std::hypot(x1.x - x0.x, x1.y - x0.y);
  EXPECT_GT(moved, 1.0) << "the twin's body walked";
  EXPECT_GT(r.tw->robot_truth().yaw - yaw0, 0.3);
  const auto calls = r.tw->sport_calls();
  int moves = 0;
  for (const auto& c : calls)
    if (c.api_id == sport_api::kMove) {
      ++moves;
      EXPECT_TRUE(c.noreply);
    }
  EXPECT_GE(moves, 80) << "one Move per command at the console's 50 Hz";

  // The console falls silent: the watchdog gives StopMove, then Damp.
  const size_t mark = r.calls();
  ASSERT_TRUE(wait_until([&] { return without_moves(r.apis_since(mark)).size() >= 2; }, 3.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(without_moves(r.apis_since(mark)), kStopThenDamp) << "Moves in flight at the mark aside";
  EXPECT_EQ(r.bridge->report().cause, SportStopCause::cmd_timeout);
  ASSERT_TRUE(wait_until([&] { return r.states.get().mode == 1; }, 2.0));
  EXPECT_EQ(r.tw->robot_mode(), "sport 7");  // the service is damped
  EXPECT_NEAR(r.tw->sport_velocity()[0], 0.0, 1e-9);
  EXPECT_EQ(r.bridge->report().reply_errors, 0);
  EXPECT_GT(r.bridge->report().replies, 2);
}

// The twin's default sport body: the walking go2. Move walks it (the trot
// sways the yaw rate within a step, so the turn is checked over the run).
TEST(SportDds, MoveWalksTheWalkingGo2) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  SportRig r("go2walk");
  ASSERT_TRUE(r.start()) << "no rt/sportmodestate on lo";
  ASSERT_TRUE(wait_until([&] { return r.states.count() > 5; }, 5.0)) << "no ROBOT_STATE";
  ASSERT_TRUE(r.stand()) << r.tw->robot_mode();
  const auto x0 = r.tw->robot_truth().pos;
  const double yaw0 = r.tw->robot_truth().yaw;
  r.send(0.6, 0.0, 0.5, 3.0);
  const auto st = r.states.get();
  EXPECT_NEAR(st.dq[0], 0.6, 0.3) << "body-frame forward velocity in ROBOT_STATE";
  EXPECT_EQ(st.mode, 0);
  const auto x1 = r.tw->robot_truth().pos;
  EXPECT_GT(std::hypot(x1.x - x0.x, x1.y - x0.y), 1.0) << "the go2 walked";
  const double turned = r.tw->robot_truth().yaw - yaw0;
  EXPECT_GT(turned, 0.8) << "0.5 rad/s for 3 s";
  EXPECT_LT(turned, 2.2);
  EXPECT_GT(r.tw->robot_truth().height, 0.2) << "still standing";
}

TEST(SportDds, StaleCommandAndEStopGiveStopMoveThenDamp) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  SportRig r;
  ASSERT_TRUE(r.start());
  ASSERT_TRUE(r.stand());
  r.send(0.5, 0, 0, 0.5);

  // Commands that arrive 0.5 s old (cmd_max_age_s 0.1): stop at once.
  size_t mark = r.calls();
  r.send(0.5, 0, 0, 0.3, Cmd::MODE_VELOCITY, 500'000);
  ASSERT_TRUE(wait_until([&] { return without_moves(r.apis_since(mark)).size() >= 2; }, 2.0));
  EXPECT_EQ(without_moves(r.apis_since(mark)), kStopThenDamp);
  EXPECT_EQ(r.bridge->report().cause, SportStopCause::stale_command);
  EXPECT_GE(r.bridge->report().core.refused_stale, 1);

  // Up again, walk, e-stop (the console sends MODE_STOP every tick).
  ASSERT_TRUE(r.stand());
  r.send(0.5, 0, 0, 0.5);
  mark = r.calls();
  r.send(0, 0, 0, 0.5, Cmd::MODE_STOP);
  EXPECT_EQ(without_moves(r.apis_since(mark)), kStopThenDamp);
  EXPECT_EQ(r.states.get().mode, 2);
  EXPECT_EQ(r.bridge->report().cause, SportStopCause::estop);
  // While stopped, a nonzero velocity moves nothing.
  mark = r.calls();
  r.send(0.5, 0, 0, 0.3);
  EXPECT_TRUE(r.apis_since(mark).empty());
}

TEST(SportDds, ExitStopsAndDampsTheRobot) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  SportRig r;
  ASSERT_TRUE(r.start());
  ASSERT_TRUE(r.stand());
  r.send(0.5, 0, 0, 0.3);
  const size_t mark = r.calls();
  r.stop.store(true);
  r.bridge_thread.join();
  ASSERT_TRUE(wait_until([&] { return without_moves(r.apis_since(mark)).size() >= 2; }, 2.0));
  EXPECT_EQ(without_moves(r.apis_since(mark)), kStopThenDamp);
  EXPECT_EQ(r.bridge->report().cause, SportStopCause::shutdown);
}
