// The console and the twin in one process over memq://: full rounds, the
// stored rows against the events, the watchdog, e-stop, bad input of every
// kind (rejected, counted, the loop keeps ticking), HMAC, annotations and
// exports, background jobs, a deploy folder behind the Q-CBF filter, and go2.
#include <gtest/gtest.h>

#include <fstream>

#include "backend/comm/log.h"
#include "backend/console/synthetic.h"
#include "backend/sim/observation.h"
#include "backend/sim/robots/registry.h"
#include "tests/console/console_fixtures.h"

using namespace s2c;
using namespace s2c::console;
using namespace s2c::console::testing;
using s2c_lcm::operator_cmd_t;
using s2c_lcm::robot_cmd_t;
using s2c_lcm::round_event_t;

namespace {

const s2c_lcm::link_health_t* link(const s2c_lcm::console_status_t& st, const std::string& ch) {
  for (const auto& l : st.links)
    if (l.channel == ch) return &l;
  return nullptr;
}

std::vector<std::string> event_kinds(trial::TrialStore& store, int64_t round) {
  std::vector<std::string> k;
  for (const auto& e : store.events(round)) k.push_back(e.kind);
  return k;
}

}  // namespace

// The walking go2 in the twin: the console sends velocity commands scaled by
// the walker's limits, the twin walks the 12-joint go2, and a scripted
// attacker walks it around a still human to a touchdown.
TEST(ConsoleLive, WalkingGo2InTheTwinScoresAScriptedTouchdown) {
  auto c = quick_config();
  c.console.robot = "go2walk";
  c.game.episode_s = 10.0;
  c.twin.human_strategy = "still";
  Live live(c);
  auto& ui = *live.ui;
  ASSERT_TRUE(ui.wait_status());
  auto methods = ui.status().methods;
  EXPECT_NE(std::find(methods.begin(), methods.end(), "goal"), methods.end())
      << "go2walk gets the planar robot's built-in strategies";
  ASSERT_TRUE(wait_until([&] { return live.twin->stats().tracker_poses > 20; }));
  const double x0 = live.twin->robot_truth().pos.x;
  ui.arm("attacker", "goal");
  ASSERT_TRUE(ui.wait_event(round_event_t::ARMED)) << live.console->counters().last_rejection;
  ui.start();
  ASSERT_TRUE(ui.wait_event(round_event_t::STARTED));
  auto fin = ui.wait_event(round_event_t::FINISHED, 40);
  ASSERT_TRUE(fin) << "no outcome; last rejection: " << live.console->counters().last_rejection;
  EXPECT_EQ(fin->ev.cause, std::string("touchdown"));
  EXPECT_EQ(fin->ev.winner, std::string("robot"));
  EXPECT_TRUE(fin->ev.robot_safe);
  EXPECT_GT(live.twin->robot_truth().pos.x - x0, 2.0) << "the go2 walked to the line";
  EXPECT_GT(live.twin->robot_truth().height, 0.2) << "standing";
  live.shutdown();
}

TEST(ConsoleLive, FullRoundInTwinModeStoredRowMatchesTheEvents) {
  auto c = quick_config();
  Live live(c);
  auto& ui = *live.ui;
  ASSERT_TRUE(ui.wait_status());
  EXPECT_EQ(ui.session_id(), live.console->session_id());
  EXPECT_TRUE(ui.status().twin);
  EXPECT_FALSE(ui.status().hmac_required);
  // Built-in methods for a planar robot: the scripted strategies.
  auto methods = ui.status().methods;
  EXPECT_NE(std::find(methods.begin(), methods.end(), "goal"), methods.end());

  // Wait for fresh twin data, then arm and start.
  ASSERT_TRUE(wait_until([&] { return live.twin->stats().tracker_poses > 20; }));
  ui.arm("attacker", "goal");
  auto armed = ui.wait_event(round_event_t::ARMED);
  ASSERT_TRUE(armed) << live.console->counters().last_rejection;
  EXPECT_EQ(armed->ev.method, "goal");
  EXPECT_EQ(armed->ev.robot_role, "attacker");
  ui.start();
  auto started = ui.wait_event(round_event_t::STARTED);
  ASSERT_TRUE(started);
  auto fin = ui.wait_event(round_event_t::FINISHED, 30);
  ASSERT_TRUE(fin) << "no outcome; last rejection: " << live.console->counters().last_rejection;
  EXPECT_GT(ui.running_states(), 10);
  // The phase goes back to idle after finished_hold_s.
  ASSERT_TRUE(wait_until([&] { return ui.last_state().phase == s2c_lcm::trial_state_t::PHASE_IDLE; }));
  live.shutdown();

  const int64_t r = fin->ev.round_id;
  EXPECT_EQ(r, armed->ev.round_id);
  auto row = live.store->round(r);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->state, trial::RoundState::finished);
  EXPECT_EQ(row->session, live.console->session_id());
  EXPECT_EQ(row->method, "goal");
  EXPECT_EQ(row->role, "attacker");
  EXPECT_EQ(row->winner, fin->ev.winner);
  EXPECT_EQ(row->cause, fin->ev.cause);
  EXPECT_EQ(row->fault, fin->ev.fault);
  EXPECT_EQ(*row->robot_safe, bool(fin->ev.robot_safe));
  EXPECT_NEAR(*row->duration_s, fin->ev.duration_s, 1e-4);
  EXPECT_EQ(row->interventions, fin->ev.interventions);
  EXPECT_LE(*row->duration_s, c.game.episode_s + 1e-6);
  EXPECT_TRUE(row->hps.has_value());
  if (row->hps) {
    EXPECT_NEAR(*row->hps, fin->ev.human_peak_speed, 1e-4);
  }
  EXPECT_FALSE(fin->ev.winner.empty());
  EXPECT_FALSE(fin->ev.cause.empty());
  if (fin->ev.cause == "time_out") {
    EXPECT_EQ(fin->ev.winner, "human");  // the attacker failed to score
  }
  EXPECT_EQ(event_kinds(*live.store, r),
            (std::vector<std::string>{"armed", "countdown", "started", "finished"}));
  // The round's LCM log is complete and holds the round's traffic.
  ASSERT_FALSE(row->log_path.empty());
  ASSERT_TRUE(fs::exists(row->log_path)) << row->log_path;
  comm::LogReader log(row->log_path);
  int states = 0, events = 0;
  while (auto e = log.next()) {
    states += e->channel == comm::channel::kTrialState;
    events += e->channel == comm::channel::kRoundEvent;
  }
  EXPECT_GT(states, 10);
  EXPECT_GE(events, 3);  // armed, started, finished
}

TEST(ConsoleLive, WatchdogCutsTheRobotStreamSafeStopAndAbortWithReason) {
  auto c = quick_config();
  c.game.episode_s = 30;  // long enough that only the watchdog ends it
  Live live(c);
  auto& ui = *live.ui;
  ASSERT_TRUE(ui.wait_status());
  ASSERT_TRUE(wait_until([&] { return live.twin->stats().tracker_poses > 20; }));
  ui.arm("defender", "intercept");
  ASSERT_TRUE(ui.wait_event(round_event_t::ARMED));
  ui.start();
  ASSERT_TRUE(ui.wait_event(round_event_t::STARTED));
  ASSERT_TRUE(wait_until([&] { return ui.running_states() > 25; }));
  const int64_t cut_at = ui.order();
  live.twin->set_robot_stream(false);  // the robot's state stream stops mid-round
  auto ab = ui.wait_event(round_event_t::ABORTED, 10);
  ASSERT_TRUE(ab);
  EXPECT_NE(ab->ev.reason.find("watchdog"), std::string::npos) << ab->ev.reason;
  EXPECT_NE(ab->ev.reason.find("ROBOT_STATE"), std::string::npos) << ab->ev.reason;
  // Safe-stop commands from the trip on: MODE_DAMPING, and the twin stops.
  ASSERT_TRUE(wait_until([&] {
    auto cmds = ui.cmds();
    int n = 0;
    for (const auto& k : cmds) n += k.order > ab->order;
    return n >= 5;
  }));
  auto cmds = ui.cmds();
  int after = 0, damping_before_event = 0;
  for (const auto& k : cmds) {
    if (k.order > ab->order) {
      ++after;
      EXPECT_EQ(k.cmd.mode, robot_cmd_t::MODE_DAMPING);
    } else if (k.order > cut_at && k.cmd.mode == robot_cmd_t::MODE_DAMPING) {
      ++damping_before_event;
    }
  }
  EXPECT_GE(after, 5);
  EXPECT_GE(damping_before_event, 1);  // the safe stop went out before the abort was announced
  ASSERT_TRUE(wait_until([&] { return live.twin->robot_mode() == "stopped"; }, 5));
  EXPECT_GE(live.console->counters().watchdog_trips, 1);
  live.shutdown();
  auto row = live.store->round(ab->ev.round_id);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->state, trial::RoundState::aborted);
  EXPECT_EQ(row->aborted_reason, ab->ev.reason);
  auto kinds = event_kinds(*live.store, row->id);
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), "watchdog"), kinds.end());
}

TEST(ConsoleLive, EstopActsAtOnceFromAnySenderAndLatchesUntilReset) {
  auto c = quick_config();
  c.game.episode_s = 30;
  Live live(c);
  auto& ui = *live.ui;
  ASSERT_TRUE(ui.wait_status());
  ASSERT_TRUE(wait_until([&] { return live.twin->stats().tracker_poses > 20; }));
  ui.arm("attacker", "zigzag");
  ui.start();
  ASSERT_TRUE(ui.wait_event(round_event_t::STARTED));
  ASSERT_TRUE(wait_until([&] { return ui.running_states() > 10; }));
  // Wrong session id and no HMAC: an e-stop is still accepted.
  ui.send(operator_cmd_t::ESTOP, "", "", int64_t(999));
  auto es = ui.wait_event(round_event_t::ESTOP, 5);
  ASSERT_TRUE(es);
  // ESTOP is published at once; ABORTED once the store has the aborted round.
  auto ab = ui.wait_event(round_event_t::ABORTED, 5);
  ASSERT_TRUE(ab);
  EXPECT_EQ(ab->ev.reason, "e-stop");
  ASSERT_TRUE(wait_until([&] {
    int n = 0;
    for (const auto& k : ui.cmds()) n += k.order > es->order;
    return n >= 5;
  }));
  // The command just before the e-stop event is already MODE_STOP (sent first),
  // and every later one too.
  auto cmds = ui.cmds();
  const Recorder::Cmd* last_before = nullptr;
  for (const auto& k : cmds) {
    if (k.order < es->order) last_before = &k;
    if (k.order > es->order) {
      EXPECT_EQ(k.cmd.mode, robot_cmd_t::MODE_STOP);
    }
  }
  ASSERT_TRUE(last_before);
  EXPECT_EQ(last_before->cmd.mode, robot_cmd_t::MODE_STOP);
  // ARM is refused while e-stopped; RESET_ESTOP goes back to idle.
  int64_t rejected = live.console->counters().commands_rejected;
  ui.arm("attacker", "goal");
  ASSERT_TRUE(wait_until([&] { return live.console->counters().commands_rejected > rejected; }));
  EXPECT_EQ(live.console->counters().last_rejection, "ARM in state estop");
  ui.send(operator_cmd_t::RESET_ESTOP);
  ASSERT_TRUE(wait_until([&] { return ui.status().state == std::string("idle"); }));
  live.shutdown();
  auto row = live.store->round(ab->ev.round_id);
  EXPECT_EQ(row->state, trial::RoundState::aborted);
  EXPECT_EQ(row->aborted_reason, "e-stop");
}

TEST(ConsoleLive, BadInputIsRejectedCountedAndTheLoopKeepsTicking) {
  auto c = quick_config();
  Live live(c);
  auto& ui = *live.ui;
  auto& bus = live.bus;
  ASSERT_TRUE(ui.wait_status());
  ASSERT_TRUE(wait_until([&] { return live.twin->stats().tracker_poses > 20; }));
  const int64_t states0 = ui.states();
  const auto k0 = live.console->counters();

  // Malformed buffers and other types' fingerprints on every input channel.
  const uint8_t junk[7] = {1, 2, 3, 4, 5, 6, 7};
  s2c_lcm::trial_state_t other{};
  auto wrong = comm::encode(other);
  for (int i = 0; i < 200; ++i)
    for (const char* ch : {comm::channel::kOperatorCmd, comm::channel::kRobotState, comm::channel::kTrackerPose}) {
      bus.publish_raw(ch, junk, sizeof junk);
      bus.publish_raw(ch, wrong.data(), wrong.size());
    }
  // Out-of-range sensor data.
  s2c_lcm::robot_state_t bad_state{};
  bad_state.utime = 1;
  bad_state.quaternion[0] = 1;
  bad_state.q[3] = std::numeric_limits<float>::quiet_NaN();
  s2c_lcm::tracker_pose_t far{};
  far.utime = 1;
  far.tracker_id = "human";
  far.position[0] = 1e6f;
  far.orientation[0] = 1;
  far.valid = true;
  s2c_lcm::tracker_pose_t stranger = far;
  stranger.tracker_id = "someone";
  stranger.position[0] = 0;
  for (int i = 0; i < 50; ++i) {
    bus.publish(comm::channel::kRobotState, bad_state);
    bus.publish(comm::channel::kTrackerPose, far);
    bus.publish(comm::channel::kTrackerPose, stranger);
  }
  // Bad commands: wrong session, unknown method, bad role, unknown command,
  // out-of-range human input, START with nothing armed, bad annotation.
  ui.send(operator_cmd_t::ARM, "attacker", "goal", int64_t(424242));
  ui.arm("attacker", "no_such_method");
  ui.arm("goalkeeper", "goal");
  ui.arm("player0", "goal");  // a role of the other game variant
  ui.send(int8_t(42));
  const int64_t sent_now = std::chrono::duration_cast<std::chrono::microseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
  s2c_lcm::operator_cmd_t fast{};
  fast.utime = sent_now;
  fast.session_id = live.console->session_id();
  fast.seq = 1'000'000;
  fast.sender = "pad";
  fast.command = operator_cmd_t::HUMAN_INPUT;
  fast.human_cmd[0] = 100.f;
  bus.publish(comm::channel::kOperatorCmd, fast);
  ui.start();
  ui.send(operator_cmd_t::ANNOTATE, "", "", std::nullopt, "", "maybe", 12345);
  ui.send(operator_cmd_t::EXPORT, "", "", std::nullopt, "xlsx");
  ui.send(operator_cmd_t::JOB, "", "dance", std::nullopt, "/nonexistent.yaml");
  // A replay of an already-used seq from the same sender.
  s2c_lcm::operator_cmd_t rep{};
  rep.utime = sent_now;
  rep.session_id = live.console->session_id();
  rep.seq = 5;
  rep.sender = "replayer";
  rep.command = operator_cmd_t::HUMAN_INPUT;
  bus.publish(comm::channel::kOperatorCmd, rep);
  bus.publish(comm::channel::kOperatorCmd, rep);
  const int expected_cmd_rejects = 11;  // ten above and the replay

  ASSERT_TRUE(wait_until([&] {
    return live.console->counters().commands_rejected - k0.commands_rejected >= expected_cmd_rejects;
  }));
  const auto k1 = live.console->counters();
  EXPECT_EQ(k1.commands_rejected - k0.commands_rejected, expected_cmd_rejects) << k1.last_rejection;
  EXPECT_EQ(k1.commands_accepted - k0.commands_accepted, 1);  // the first HUMAN_INPUT from "replayer"
  EXPECT_GE(k1.robot_states_rejected - k0.robot_states_rejected, 50);
  EXPECT_GE(k1.tracker_poses_rejected - k0.tracker_poses_rejected, 100);

  // The status counts them: per channel and in commands_rejected.
  const int64_t statuses = ui.statuses();
  ASSERT_TRUE(wait_until([&] { return ui.statuses() >= statuses + 2; }, 5));
  auto st = ui.status();
  EXPECT_GE(st.commands_rejected, expected_cmd_rejects);
  const auto* op = link(st, comm::channel::kOperatorCmd);
  const auto* rs = link(st, comm::channel::kRobotState);
  const auto* tp = link(st, comm::channel::kTrackerPose);
  ASSERT_TRUE(op && rs && tp);
  EXPECT_GE(op->rejected, 400 + expected_cmd_rejects);
  EXPECT_GE(rs->rejected, 400 + 50);
  EXPECT_GE(tp->rejected, 400 + 100);
  EXPECT_GT(rs->rate_hz, 20);  // the twin's good samples still count as the link's rate
  // Ticks kept coming through the flood, and the console still works.
  EXPECT_GT(ui.states() - states0, 25);
  ui.arm("attacker", "goal");
  ASSERT_TRUE(ui.wait_event(round_event_t::ARMED));
}

TEST(ConsoleLive, HmacRequiredWhenAKeyIsConfigured) {
  auto dir = temp_dir();
  const std::string key_path = (dir / "console.key").string();
  { std::ofstream(key_path) << "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff\n"; }
  auto c = quick_config();
  c.console.key_file = key_path;
  Live live(c, comm::HmacKey::from_file(key_path), dir);
  auto& ui = *live.ui;
  ASSERT_TRUE(ui.wait_status());
  EXPECT_TRUE(ui.status().hmac_required);
  ASSERT_TRUE(wait_until([&] { return live.twin->stats().tracker_poses > 20; }));
  const auto k0 = live.console->counters();
  ui.send(operator_cmd_t::ARM, "attacker", "goal", std::nullopt, "", "", 0, /*sign=*/false);
  // Signed with another key.
  s2c_lcm::operator_cmd_t forged{};
  forged.session_id = live.console->session_id();
  forged.seq = 99'000'000;
  forged.sender = "forger";
  forged.command = operator_cmd_t::ARM;
  forged.role = "attacker";
  forged.method = "goal";
  comm::sign(forged, comm::HmacKey::from_bytes(std::string(32, 'x')));
  live.bus.publish(comm::channel::kOperatorCmd, forged);
  ASSERT_TRUE(wait_until([&] { return live.console->counters().commands_rejected >= k0.commands_rejected + 2; }));
  EXPECT_FALSE(ui.event(round_event_t::ARMED));
  ui.arm("attacker", "goal");  // signed with the right key
  ASSERT_TRUE(ui.wait_event(round_event_t::ARMED));
  EXPECT_EQ(live.console->counters().commands_rejected, k0.commands_rejected + 2);
}

TEST(ConsoleLive, AnnotateAndExportFromCommands) {
  auto c = quick_config();
  c.game.episode_s = 1.0;
  Live live(c);
  auto& ui = *live.ui;
  ASSERT_TRUE(ui.wait_status());
  ASSERT_TRUE(wait_until([&] { return live.twin->stats().tracker_poses > 20; }));
  ui.arm("attacker", "rush");
  ui.start();
  auto fin = ui.wait_event(round_event_t::FINISHED, 20);
  ASSERT_TRUE(fin);
  ui.send(operator_cmd_t::ANNOTATE, "", "", std::nullopt, "slipped at the start", "void", 0);
  auto an = ui.wait_event(round_event_t::ANNOTATED);
  ASSERT_TRUE(an);
  EXPECT_EQ(an->ev.round_id, fin->ev.round_id);
  ui.send(operator_cmd_t::EXPORT, "", "", std::nullopt, "csv");
  auto ex = ui.wait_event(round_event_t::EXPORTED);
  ASSERT_TRUE(ex);
  live.shutdown();
  ASSERT_TRUE(fs::exists(ex->ev.reason)) << ex->ev.reason;
  std::ifstream in(ex->ev.reason);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("rush"), std::string::npos);
  auto ann = live.store->annotations(fin->ev.round_id);
  ASSERT_EQ(ann.size(), 1u);
  EXPECT_EQ(ann[0].text, "slipped at the start");
  EXPECT_EQ(ann[0].outcome_override, "void");
  EXPECT_EQ(live.store->round(fin->ev.round_id)->winner, fin->ev.winner);  // the original is kept
}

TEST(ConsoleLive, BackgroundJobProgressIsReportedInTheStatus) {
  auto dir = temp_dir();
  const std::string exe = (dir / "fake-s2c").string();
  {
    std::ofstream f(exe);
    f << "#!/bin/sh\n"
         "# stands in for `s2c train --config C --out D`: plain progress lines on stderr\n"
         "[ \"$1\" = train ] || exit 3\n"
         "for i in 1 2 3 4; do echo \"train $i/4 it | 10 steps/s\" >&2; sleep 0.1; done\n"
         "test -d \"$5\" || exit 4\n";
  }
  fs::permissions(exe, fs::perms::owner_all);
  const std::string cfg = (dir / "job.yaml").string();
  { std::ofstream(cfg) << "train:\n  seed: 3\n"; }
  auto c = quick_config();
  c.console.s2c_exe = exe;
  Live live(c, std::nullopt, dir);
  auto& ui = *live.ui;
  ASSERT_TRUE(ui.wait_status());
  ui.send(operator_cmd_t::JOB, "", "train", std::nullopt, cfg);
  ASSERT_TRUE(wait_until([&] {
    auto st = ui.status();
    return st.jobs.size() == 1 && st.jobs[0].state == "finished";
  }, 20)) << (ui.status().jobs.empty() ? "no job" : ui.status().jobs[0].line);
  auto job = ui.status().jobs[0];
  EXPECT_EQ(job.kind, "train");
  EXPECT_FLOAT_EQ(job.progress, 1.0f);
  EXPECT_NE(job.line.find("4/4"), std::string::npos) << job.line;
}

TEST(ConsoleLive, DeployFolderMethodRunsBehindTheQcbfFilter) {
  auto dir = temp_dir();
  auto c = quick_config();
  c.game.episode_s = 1.5;
  auto robot = sim::make_robot_model("planar", c.sim.robots);
  auto opp = sim::make_robot_model("human", c.sim.robots);
  MethodContext ctx;
  ctx.robot = "planar";
  ctx.opponent = "human";
  ctx.variant = "asymmetric";
  ctx.policy_obs_dim = sim::policy_obs_dim(*robot);
  ctx.filter_obs_dim = sim::filter_obs_dim(*robot);
  ctx.action_dim = robot->action_dim();
  ctx.opponent_action_dim = opp->action_dim();
  write_synthetic_deploy((dir / "deploy").string(), ctx, 3);
  c.console.deploy_dir = (dir / "deploy").string();
  Live live(c, std::nullopt, dir);
  auto& ui = *live.ui;
  ASSERT_TRUE(ui.wait_status());
  EXPECT_EQ(ui.status().methods, (std::vector<std::string>{"synthetic", "synthetic-raw"}));
  ASSERT_TRUE(wait_until([&] { return live.twin->stats().tracker_poses > 20; }));
  ui.arm("defender", "synthetic");
  ui.start();
  ASSERT_TRUE(ui.wait_event(round_event_t::STARTED));
  std::vector<s2c_lcm::trial_state_t> seen;
  ASSERT_TRUE(wait_until([&] {
    auto s = ui.last_state();
    if (s.phase == s2c_lcm::trial_state_t::PHASE_RUNNING) seen.push_back(s);
    return seen.size() > 20;
  }));
  bool filter_ran = false;
  for (const auto& s : seen) {
    filter_ran = filter_ran || s.filter.value != 0 || s.filter.q_hat != 0;
    EXPECT_EQ(s.proposed.size(), 3u);
    EXPECT_EQ(s.executed.size(), 3u);
    EXPECT_EQ(s.method, "synthetic");
  }
  EXPECT_TRUE(filter_ran);
  ASSERT_TRUE(ui.wait_event(round_event_t::FINISHED, 20)) << ui.event_log();
}

TEST(ConsoleLive, Go2StandsUpThenHoldsTheDefaultPoseWithJointTargets) {
  auto c = quick_config();
  c.console.robot = "go2";
  c.console.countdown_s = 1.8;  // the driver's stand-up (1.5 s) completes in the countdown
  c.game.episode_s = 1.0;
  Live live(c);
  auto& ui = *live.ui;
  ASSERT_TRUE(ui.wait_status());
  EXPECT_EQ(ui.status().methods, (std::vector<std::string>{"stand"}));
  ASSERT_TRUE(wait_until([&] { return live.twin->stats().tracker_poses > 20; }));
  ui.arm("defender", "stand");
  auto armed = ui.wait_event(round_event_t::ARMED);
  ASSERT_TRUE(armed);
  ui.start();
  auto fin = ui.wait_event(round_event_t::FINISHED, 30);
  ASSERT_TRUE(fin);
  const auto law = sim::go2_default_pose(c.sim.robots.go2);
  bool stand_up = false, position = false;
  for (const auto& k : ui.cmds()) {
    if (k.order < armed->order) continue;
    stand_up = stand_up || k.cmd.mode == robot_cmd_t::MODE_STAND_UP;
    if (k.cmd.mode == robot_cmd_t::MODE_POSITION && k.order < fin->order) {
      position = true;
      for (int i = 0; i < 12; ++i) EXPECT_NEAR(k.cmd.q[i], law[size_t(i)], 1e-5);
      EXPECT_FLOAT_EQ(k.cmd.kp[2], float(c.sim.robots.go2.kp[2]));
    }
  }
  EXPECT_TRUE(stand_up);
  EXPECT_TRUE(position);
  EXPECT_EQ(ui.last_state().joint_position.size(), 12u);
  // The twin's built-in Go2 driver obeyed: standing after the stand-up.
  EXPECT_TRUE(live.twin->robot_mode() == "position" || live.twin->robot_mode() == "stand_hold")
      << live.twin->robot_mode();
  EXPECT_GT(live.twin->robot_truth().height, 0.2);
}
