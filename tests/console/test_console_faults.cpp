// The console's safety path under hostile input and failing I/O (docs/RELIABILITY.md):
// an e-stop that latches whatever it carries and
// whatever fails after it, aborts that cannot wedge a round, bounded clocks on
// tracker samples and commands, the hardware key rule, capped round logs.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <thread>

#include "backend/comm/log.h"
#include "backend/trial/human_metrics.h"
#include "tests/console/console_fixtures.h"

using namespace s2c;
using namespace s2c::console;
using namespace s2c::console::testing;
using s2c_lcm::operator_cmd_t;
using s2c_lcm::robot_cmd_t;
using s2c_lcm::round_event_t;

namespace {

int64_t wall_now() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The bytes of `c` with the first `marker` in its encoding replaced by `bad`
// (same length): what a sender that does not check its strings puts on the
// wire (lcm-gen itself cannot encode a string with a NUL).
std::vector<uint8_t> with_bytes(const operator_cmd_t& c, const std::string& marker, const std::string& bad) {
  auto buf = comm::encode(c);
  auto it = std::search(buf.begin(), buf.end(), marker.begin(), marker.end());
  EXPECT_NE(it, buf.end());
  EXPECT_EQ(marker.size(), bad.size());
  std::copy(bad.begin(), bad.end(), it);
  return buf;
}

operator_cmd_t command(Live& live, int8_t kind, int64_t seq) {
  operator_cmd_t c{};
  c.utime = wall_now();
  c.session_id = live.console->session_id();
  c.seq = seq;
  c.sender = "hostile-ui";
  c.command = kind;
  return c;
}

// Writes a key file into `dir` and points the console at it.
void configure_key(app::Config& c, const fs::path& dir) {
  std::ofstream(dir / "console.key") << "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff\n";
  c.console.key_file = (dir / "console.key").string();
}

// Waits for a running round armed and started through the recorder.
void run_a_round(Live& live) {
  auto& ui = *live.ui;
  ASSERT_TRUE(ui.wait_status());
  ASSERT_TRUE(wait_until([&] { return live.twin->stats().tracker_poses > 20; }));
  ui.arm("attacker", "goal");
  ASSERT_TRUE(ui.wait_event(round_event_t::ARMED)) << live.console->counters().last_rejection;
  ui.start();
  ASSERT_TRUE(ui.wait_event(round_event_t::STARTED)) << live.console->counters().last_rejection;
  ASSERT_TRUE(wait_until([&] { return ui.running_states() > 5; }));
}

// From the first stop after order `after` (the e-stop taking effect; ticks
// before the console dispatched it may still send ordinary commands), every
// ROBOT_CMD is a stop, and there are at least `n`.
void expect_only_stops_after(Recorder& ui, int64_t after, size_t n) {
  auto first_stop = [&]() -> int64_t {
    for (const auto& c : ui.cmds())
      if (c.order > after && c.cmd.mode == robot_cmd_t::MODE_STOP) return c.order;
    return -1;
  };
  ASSERT_TRUE(wait_until([&] {
    int64_t f = first_stop();
    size_t k = 0;
    for (const auto& c : ui.cmds())
      if (f >= 0 && c.order >= f) ++k;
    return k >= n;
  }));
  const int64_t from = first_stop();
  size_t stops = 0, others = 0;
  for (const auto& c : ui.cmds()) {
    if (c.order < from) continue;
    (c.cmd.mode == robot_cmd_t::MODE_STOP ? stops : others)++;
  }
  EXPECT_EQ(others, 0u) << stops << " stops, then " << others << " ordinary commands after the e-stop";
  EXPECT_GE(stops, n);
}

// Fills the store until SQLite has no room left (max_page_count at its size).
void fill_store(trial::TrialStore& store, int64_t session) {
  store.limit_size(1);
  for (size_t payload : {4000u, 400u, 40u, 4u}) {
    std::string p = "\"" + std::string(payload, 'x') + "\"";
    for (int i = 0; i < 100000; ++i) {
      try {
        store.add_event(session, std::nullopt, wall_now(), "filler", p);
      } catch (const std::exception&) {
        break;
      }
    }
  }
}

}  // namespace

// ---------------------------------------------------------------- the e-stop

TEST(ConsoleFaults, EstopWithANulInItsSenderLatchesWhileAKeyIsConfigured) {
  auto c = quick_config();
  auto dir = temp_dir();
  configure_key(c, dir);
  auto key = comm::HmacKey::from_file(c.console.key_file);
  Live live(c, key, dir);
  run_a_round(live);
  auto& ui = *live.ui;

  operator_cmd_t e = command(live, operator_cmd_t::ESTOP, 1);
  e.sender = "op#x";
  auto bytes = with_bytes(e, "op#x", std::string("op\0x", 4));
  const int64_t before = ui.order();
  live.bus.publish_raw(comm::channel::kOperatorCmd, bytes.data(), bytes.size());
  ASSERT_TRUE(wait_until([&] { return live.console->phase() == Phase::estop; }, 5))
      << "phase " << phase_name(live.console->phase());
  expect_only_stops_after(ui, before, 50);  // a second of ticks: every one a stop
  EXPECT_EQ(live.console->phase(), Phase::estop);
  auto aborted = ui.wait_event(round_event_t::ABORTED, 5);
  ASSERT_TRUE(aborted);
  EXPECT_EQ(aborted->ev.reason, "e-stop");
  auto ev = ui.wait_event(round_event_t::ESTOP, 5);
  ASSERT_TRUE(ev);
  EXPECT_NE(ev->ev.reason.find("op\\x00x"), std::string::npos) << ev->ev.reason;  // escaped
  EXPECT_EQ(live.console->counters().handler_errors, 0);
  live.shutdown();
  auto row = live.store->round(aborted->ev.round_id);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->state, trial::RoundState::aborted);
}

TEST(ConsoleFaults, EstopLatchesWhenTheStoreIsFullAndOnlyResetUndoesIt) {
  auto c = quick_config();
  c.game.episode_s = 8.0;
  Live live(c);
  run_a_round(live);
  auto& ui = *live.ui;
  fill_store(*live.store, live.console->session_id());

  const int64_t before = ui.order();
  ui.send(operator_cmd_t::ESTOP);
  ASSERT_TRUE(wait_until([&] { return live.console->phase() == Phase::estop; }, 5))
      << "phase " << phase_name(live.console->phase());
  // Commands that would move the robot are refused in estop.
  ui.arm("attacker", "goal");
  ui.start();
  expect_only_stops_after(ui, before, 50);
  EXPECT_GT(live.console->counters().io_errors, 0) << "the full store must have been noticed";
  ASSERT_TRUE(wait_until([&] { return ui.status().io_errors > 0 && ui.status().estops == 1; }, 5));
  EXPECT_NE(ui.status().io_error.find("full"), std::string::npos) << ui.status().io_error;
  EXPECT_EQ(ui.status().state, "estop");
  // RESET_ESTOP is the way out (the store still refuses its event: control goes on).
  ui.send(operator_cmd_t::RESET_ESTOP);
  ASSERT_TRUE(wait_until([&] { return live.console->phase() == Phase::idle; }, 5))
      << live.console->counters().last_rejection;
}

TEST(ConsoleFaults, AbortWithANulInItsTextIsRefusedAndTheRoundStillEnds) {
  auto c = quick_config();
  Live live(c);
  run_a_round(live);
  auto& ui = *live.ui;
  operator_cmd_t a = command(live, operator_cmd_t::ABORT, wall_now());
  a.text = "why#";
  auto bytes = with_bytes(a, "why#", std::string("wh\0#", 4));
  const int64_t rejected = live.console->counters().commands_rejected;
  live.bus.publish_raw(comm::channel::kOperatorCmd, bytes.data(), bytes.size());
  ASSERT_TRUE(wait_until([&] { return live.console->counters().commands_rejected > rejected; }, 5));
  EXPECT_NE(live.console->counters().last_rejection.find("NUL"), std::string::npos);
  // The round goes on to its outcome, and no tick fails on the way.
  ASSERT_TRUE(ui.wait_event(round_event_t::FINISHED, 20)) << ui.event_log();
  EXPECT_EQ(live.console->counters().handler_errors, 0);
  // A real abort with a long, escape-laden text works and is stored as given.
  ui.arm("attacker", "goal");
  ASSERT_TRUE(ui.wait_event(round_event_t::ARMED, 5, 0));
  const int64_t mark = ui.order();
  ui.send(operator_cmd_t::ABORT, "", "", std::nullopt, "slipped \x1b[31m red");
  auto ab = ui.wait_event(round_event_t::ABORTED, 5, mark);
  ASSERT_TRUE(ab) << live.console->counters().last_rejection;
  EXPECT_EQ(ab->ev.reason, "operator abort: slipped \x1b[31m red");
  live.shutdown();
}

TEST(ConsoleFaults, AbortFailingToReachTheStoreStillEndsTheRound) {
  auto c = quick_config();
  c.game.episode_s = 8.0;
  Live live(c);
  run_a_round(live);
  auto& ui = *live.ui;
  fill_store(*live.store, live.console->session_id());
  const int64_t mark = ui.order();
  ui.send(operator_cmd_t::ABORT, "", "", std::nullopt, "store is full");
  ASSERT_TRUE(ui.wait_event(round_event_t::ABORTED, 5, mark));
  ASSERT_TRUE(wait_until([&] { return live.console->phase() == Phase::idle; }, 5));
  // Ticks go on: TRIAL_STATE keeps coming, in idle.
  const int64_t states = ui.states();
  ASSERT_TRUE(wait_until([&] { return ui.states() > states + 25; }, 5));
  EXPECT_EQ(ui.last_state().phase, s2c_lcm::trial_state_t::PHASE_IDLE);
  EXPECT_GT(live.console->counters().io_errors, 0);
  // The store refuses a new round, so ARM is refused, and the robot stays damped.
  ui.arm("attacker", "goal");
  ASSERT_TRUE(wait_until([&] {
    return live.console->counters().last_rejection.find("trial store") != std::string::npos;
  }, 5)) << live.console->counters().last_rejection;
  EXPECT_EQ(live.console->phase(), Phase::idle);
  live.shutdown();  // a clean shutdown with a full store
}

// ---------------------------------------------------------------- clocks

// Another process holding the store's write lock (a `s2c trials` export, a
// backup, a slow disk's fsync) stalls every store write for as long as it
// holds it. The 50 Hz loop must not wait with it: ROBOT_CMD keeps flowing,
// the ARM completes once the store has the round, and an e-stop while an ARM
// waits still stops the robot at once and refuses the ARM afterwards.
TEST(ConsoleFaults, AStoreLockedByAnotherProcessNeverPausesRobotCommands) {
  auto c = quick_config();
  Live live(c);
  auto& ui = *live.ui;
  ASSERT_TRUE(ui.wait_status());
  ASSERT_TRUE(wait_until([&] { return live.twin->stats().tracker_poses > 20; }));
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(live.store_path.c_str(), &other), SQLITE_OK);
  auto lock = [&] { ASSERT_EQ(sqlite3_exec(other, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK); };
  auto unlock = [&] { ASSERT_EQ(sqlite3_exec(other, "COMMIT", nullptr, nullptr, nullptr), SQLITE_OK); };
  // The largest gap between ROBOT_CMDs (their send times) after order `mark`.
  auto max_gap_us = [&](int64_t mark, size_t* n) {
    int64_t prev = -1, gap = 0;
    *n = 0;
    for (const auto& k : ui.cmds()) {
      if (k.order <= mark) continue;
      if (prev >= 0) gap = std::max(gap, k.cmd.utime - prev);
      prev = k.cmd.utime;
      ++*n;
    }
    return gap;
  };
  constexpr double kHoldS = 1.5;

  // 1. ARM + START while the store is locked.
  lock();
  const int64_t mark = ui.order();
  ui.arm("attacker", "goal");
  ui.start();
  std::this_thread::sleep_for(std::chrono::duration<double>(kHoldS));
  size_t n = 0;
  const int64_t gap = max_gap_us(mark, &n);
  EXPECT_FALSE(ui.event(round_event_t::ARMED, mark)) << "ARMED before the store had the round";
  unlock();
  EXPECT_GE(n, size_t(0.8 * kHoldS * 50)) << "ROBOT_CMD stopped while the store was locked";
  EXPECT_LT(gap, 150'000) << "ROBOT_CMD paused " << gap / 1000 << " ms while the store was locked";
  ASSERT_TRUE(ui.wait_event(round_event_t::ARMED, 10, mark)) << live.console->counters().last_rejection;
  ASSERT_TRUE(ui.wait_event(round_event_t::STARTED, 10, mark)) << live.console->counters().last_rejection;
  auto fin = ui.wait_event(round_event_t::FINISHED, 30, mark);
  ASSERT_TRUE(fin) << ui.event_log();
  auto row = live.store->round(fin->ev.round_id);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->state, trial::RoundState::finished) << "FINISHED was announced before the store had it";
  ASSERT_TRUE(wait_until([&] { return live.console->phase() == Phase::idle; }, 10));

  // 2. An e-stop while the ARM waits for the locked store.
  lock();
  const int64_t mark2 = ui.order();
  ui.arm("attacker", "goal");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const int64_t before_estop = ui.order();
  ui.send(operator_cmd_t::ESTOP);
  expect_only_stops_after(ui, before_estop, 20);
  unlock();
  ASSERT_TRUE(wait_until([&] {
    return live.console->counters().last_rejection.find("ARM in state estop") != std::string::npos;
  }, 10)) << live.console->counters().last_rejection;
  EXPECT_EQ(live.console->phase(), Phase::estop);
  EXPECT_FALSE(ui.event(round_event_t::ARMED, mark2));
  // The refused ARM's round is announced aborted, so that the bus and the
  // store agree on it.
  auto ab = ui.wait_event(round_event_t::ABORTED, 5, mark2);
  live.shutdown();
  auto last = live.store->round(live.store->last_round_id());
  ASSERT_TRUE(last);
  EXPECT_EQ(last->state, trial::RoundState::aborted) << "the refused ARM's round is left live in the store";
  ASSERT_TRUE(ab) << ui.event_log();
  EXPECT_EQ(ab->ev.round_id, last->id);
  EXPECT_NE(ab->ev.reason.find("ARM in state estop"), std::string::npos) << ab->ev.reason;
  sqlite3_close(other);
}

// Stopping the console while an ARM waits for a locked store: the ARM is
// refused, its round is stored aborted, and no round log is opened for it.
TEST(ConsoleFaults, StoppingWhileAnArmWaitsForTheStoreRefusesTheArm) {
  auto c = quick_config();
  Live live(c);
  auto& ui = *live.ui;
  ASSERT_TRUE(ui.wait_status());
  ASSERT_TRUE(wait_until([&] { return live.twin->stats().tracker_poses > 20; }));
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(live.store_path.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  const int64_t before = live.store->last_round_id();
  ui.arm("attacker", "goal");
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::thread unlock([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    sqlite3_exec(other, "COMMIT", nullptr, nullptr, nullptr);
  });
  live.shutdown();  // the loop's shutdown() waits for the store, then refuses the ARM
  unlock.join();
  sqlite3_close(other);
  EXPECT_NE(live.console->counters().last_rejection.find("stopping"), std::string::npos)
      << live.console->counters().last_rejection;
  EXPECT_FALSE(ui.event(round_event_t::ARMED));
  const int64_t id = live.store->last_round_id();
  ASSERT_GT(id, before) << "the ARM's round never reached the store";
  auto row = live.store->round(id);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->state, trial::RoundState::aborted);
  EXPECT_TRUE(row->log_path.empty()) << "a log was opened for a refused ARM: " << row->log_path;
  live.bus.drain();  // memq: what the console published while stopping reaches the recorder
  auto ab = ui.event(round_event_t::ABORTED);
  ASSERT_TRUE(ab) << "the refused ARM's stored round was never announced ABORTED: " << ui.event_log();
  EXPECT_EQ(ab->ev.round_id, id);
  EXPECT_NE(ab->ev.reason.find("stopping"), std::string::npos) << ab->ev.reason;
}

TEST(ConsoleFaults, AFutureDatedTrackerSampleIsRefusedAndTheVelocityStaysLive) {
  auto c = quick_config();
  c.game.episode_s = 8.0;
  Live live(c);
  run_a_round(live);
  auto& ui = *live.ui;
  s2c_lcm::tracker_pose_t p{};
  p.utime = wall_now() + 3600'000'000LL;  // an hour ahead: a tracker clock stepped forward
  p.tracker_id = c.console.robot_tracker;
  p.position[0] = 1.0f;
  p.orientation[0] = 1.0f;
  p.valid = true;
  const int64_t rejected = live.console->counters().tracker_poses_rejected;
  live.bus.publish(comm::channel::kTrackerPose, p);
  ASSERT_TRUE(wait_until([&] { return live.console->counters().tracker_poses_rejected > rejected; }, 5));
  // The robot keeps a live velocity estimate: it is not frozen at one value.
  std::vector<float> vx;
  ASSERT_TRUE(wait_until([&] {
    auto s = ui.last_state();
    if (s.phase == s2c_lcm::trial_state_t::PHASE_RUNNING &&
        (vx.empty() || vx.back() != s.robot.velocity[0]))
      vx.push_back(s.robot.velocity[0]);
    return vx.size() >= 10;
  }, 10)) << "robot velocity froze at " << (vx.empty() ? 0.f : vx.back());
  live.shutdown();
}

TEST(TrackerFilter, OneFutureSampleCannotStallTheEstimate) {
  trial::KinematicsParams kp;
  trial::HumanKinematics f(kp);
  // Walking at 1 m/s along x, 100 Hz.
  for (int k = 0; k < 50; ++k) f.update({k * 0.01, k * 0.01, 0.0, true});
  EXPECT_NEAR(f.vx(), 1.0, 0.05);
  f.update({3600.0, 0.5, 0.0, true});  // one sample stamped an hour ahead
  // Real samples again; within a few the filter follows them.
  int accepted = 0;
  for (int k = 51; k < 100; ++k) accepted += f.update({k * 0.01, k * 0.01, 0.0, true});
  EXPECT_GE(accepted, 40) << "the filter dropped the real samples";
  EXPECT_NEAR(f.vx(), 1.0, 0.1);
}

TEST(ConsoleFaults, SignedCommandsOutsideTheFreshnessWindowAreRefused) {
  auto c = quick_config();
  auto dir = temp_dir();
  configure_key(c, dir);
  c.console.command_window_s = 10;
  auto key = comm::HmacKey::from_file(c.console.key_file);
  Live live(c, key, dir);
  auto& ui = *live.ui;
  ASSERT_TRUE(ui.wait_status());
  ASSERT_TRUE(wait_until([&] { return live.twin->stats().tracker_poses > 20; }));
  operator_cmd_t old = command(live, operator_cmd_t::ARM, 1);
  old.utime = wall_now() - 3600'000'000LL;  // captured an hour ago, validly signed
  old.role = "attacker";
  old.method = "goal";
  comm::sign(old, key);
  const int64_t rejected = live.console->counters().commands_rejected;
  live.bus.publish(comm::channel::kOperatorCmd, old);
  ASSERT_TRUE(wait_until([&] { return live.console->counters().commands_rejected > rejected; }, 5));
  EXPECT_NE(live.console->counters().last_rejection.find("freshness"), std::string::npos)
      << live.console->counters().last_rejection;
  EXPECT_EQ(live.console->phase(), Phase::idle);
  // A fresh one from the same sender (higher seq) is accepted.
  ui.arm("attacker", "goal");
  ASSERT_TRUE(ui.wait_event(round_event_t::ARMED, 5)) << live.console->counters().last_rejection;
  live.shutdown();
}

TEST(ConsoleFaults, SessionIdsAreRandomSoCommandsDoNotCarryOverToAnotherStore) {
  auto c = quick_config();
  auto d = temp_dir();
  comm::Bus bus("memq://");
  trial::TrialStore a((d / "a.db").string()), b((d / "b.db").string());
  Console ca(console_setup(c, (d / "a.db").string()), bus, a);
  Console cb(console_setup(c, (d / "b.db").string()), bus, b);
  EXPECT_NE(ca.session_id(), cb.session_id());
  EXPECT_GT(ca.session_id(), 1000000) << "not a row number";
  EXPECT_GT(cb.session_id(), 1000000);
}

// ---------------------------------------------------------------- who may command

TEST(ConsoleFaults, HardwareWithoutAKeyNeedsTheOperatorsExplicitConsent) {
  auto c = quick_config();
  c.console.robot = "go2";
  auto d = temp_dir();
  comm::Bus bus("memq://");
  trial::TrialStore store((d / "t.db").string());
  try {
    Console hw(console_setup(c, (d / "t.db").string(), /*twin=*/false), bus, store);
    FAIL() << "a hardware console without a key must not start";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("console.key_file"), std::string::npos) << e.what();
  }
  c.console.allow_unsigned = true;
  EXPECT_NO_THROW(Console(console_setup(c, (d / "t.db").string(), false), bus, store));
  // Twins need no key.
  c.console.allow_unsigned = false;
  EXPECT_NO_THROW(Console(console_setup(c, (d / "t.db").string(), true), bus, store));
}

// ---------------------------------------------------------------- inputs

TEST(ConsoleFaults, RangeChecksAndLostTagsDoNotCountAsFreshData) {
  auto c = quick_config();
  Live live(c);
  auto& ui = *live.ui;
  ASSERT_TRUE(ui.wait_status());
  ASSERT_TRUE(wait_until([&] { return live.twin->stats().tracker_poses > 20; }));
  s2c_lcm::robot_state_t st{};
  st.utime = wall_now();
  st.quaternion[0] = 1;
  st.battery_voltage = 1e9f;
  const auto k0 = live.console->counters();
  live.bus.publish(comm::channel::kRobotState, st);
  st.battery_voltage = std::numeric_limits<float>::quiet_NaN();
  live.bus.publish(comm::channel::kRobotState, st);
  st.battery_voltage = 25;
  st.foot_force[2] = 30000;
  live.bus.publish(comm::channel::kRobotState, st);
  ASSERT_TRUE(wait_until([&] { return live.console->counters().robot_states_rejected >= k0.robot_states_rejected + 3; }, 5));

  // A lost tag is counted as not accepted in link health.
  const auto handler0 = live.bus.channel_stats(comm::channel::kTrackerPose).rejected_handler;
  s2c_lcm::tracker_pose_t lost{};
  lost.utime = wall_now();
  lost.tracker_id = c.console.human_tracker;
  lost.valid = false;
  for (int i = 0; i < 5; ++i) live.bus.publish(comm::channel::kTrackerPose, lost);
  ASSERT_TRUE(wait_until([&] {
    return live.bus.channel_stats(comm::channel::kTrackerPose).rejected_handler >= handler0 + 5;
  }, 5));
  live.shutdown();
}

TEST(ConsoleFaults, RoundLogsRecordTheProjectsChannelsUpToTheirCap) {
  auto c = quick_config();
  c.console.log_max_mb = 0.2;  // 200 kB
  Live live(c);
  run_a_round(live);
  auto& ui = *live.ui;
  // Someone floods an unrelated channel and the command channel with big junk.
  std::vector<uint8_t> junk(30000, 0x5a);
  for (int i = 0; i < 40; ++i) {
    live.bus.publish_raw("SOMEONE_ELSES_CHANNEL", junk.data(), junk.size());
    live.bus.publish_raw(comm::channel::kOperatorCmd, junk.data(), junk.size());
  }
  ASSERT_TRUE(wait_until([&] { return ui.status().io_errors > 0; }, 10)) << "the cap was never reported";
  EXPECT_NE(ui.status().io_error.find("size cap"), std::string::npos) << ui.status().io_error;
  // The round itself is unaffected.
  ASSERT_TRUE(ui.wait_event(round_event_t::FINISHED, 20)) << ui.event_log();
  live.shutdown();
  auto row = live.store->round(live.console->round_id());
  ASSERT_TRUE(row);
  ASSERT_FALSE(row->log_path.empty());
  ASSERT_TRUE(fs::exists(row->log_path)) << row->log_path;
  EXPECT_LE(fs::file_size(row->log_path), 200'000u);
  comm::LogReader in(row->log_path);
  for (const auto& e : in.read_all()) EXPECT_NE(e.channel, "SOMEONE_ELSES_CHANNEL");
  bool stopped = false;
  for (const auto& e : live.store->events(row->id)) stopped |= e.kind == "log_stopped";
  EXPECT_TRUE(stopped);
}
