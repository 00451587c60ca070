// `s2c console` under hostile traffic (label `lcm`, inside tests/tools/lcm-netns):
// console and twin as separate processes over udpm://, rounds played with
// signed `s2c ctl` commands while tests/tools/hostile_publisher floods every
// input channel (and a few unknown ones) for more than 30 s. Checks: the loop
// keeps its budget, ROBOT_CMD never stops, an e-stop (with a NUL byte in its
// sender, unsigned) latches under attack until a signed RESET_ESTOP, forged
// resets do not undo it, signed-but-stale commands (ANNOTATEs: harmless when
// wrongly accepted, and visible) and NUL-carrying ones are refused, the
// velocity estimates survive future-dated tracker poses, every stored round
// matches its ROUND_EVENTs, round logs hold only the project's channels
// within their size cap, stderr stays bounded and free of peer escape bytes,
// and SIGINT ends the console with exit code 0.
//
// A second, shorter run without a key (session id only) checks that peer
// strings with NUL bytes reaching the command handlers (an ABORT's text)
// cannot break the console or its shutdown.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include "backend/comm/log.h"
#include "backend/trial/store.h"
#include "tests/app/cli.h"
#include "tests/console/live_rig.h"
#include "tests/tools/hostile_publisher.h"
#include "tests/tools/netns.h"

using namespace s2c;
using namespace s2c::test::live;
using s2c_lcm::operator_cmd_t;
using s2c_lcm::robot_cmd_t;
using s2c_lcm::round_event_t;

namespace {

const char* kUrl = test::kUdpmUrl;

// How long and how hard the attack is.
constexpr double kAttackS = 32;      // >= 30 s of hostile traffic
constexpr double kAttackHz = 1000;   // messages per second
constexpr double kEstopAfterS = 12;  // e-stop during the first round that starts after this
constexpr double kEstopHoldS = 3;    // latched this long under attack before the signed reset

// The loop's budget is one period (20 ms at 50 Hz). CONSOLE_STATUS gives the
// p99 of the last second, i.e. of 50 ticks: one preemption of the console by
// a compiler on this shared 2-core machine is that window's p99 (the
// benchmarks saw single 8-100 ms preemptions and wall p99s of 0.1-4 ms from
// run to run, CPU p99 0.2 ms). So: the median window keeps well inside the
// budget (5 ms, 4x margin), and at most 10 % of the windows may exceed the
// period itself.
constexpr double kP99MedianUs = 5000;
constexpr double kP99BudgetUs = 20000;
constexpr double kP99OverBudgetShare = 0.10;

// The round-log cap (a config key the console grows for this; the test reads
// `s2c config keys` and fails clearly while it is missing).
constexpr const char* kLogCapKey = "console.log_max_mb";
constexpr double kLogCapMb = 1;

// stderr: refusals are rate-limited (at most 10 lines a second), the rest is
// a handful of lines per round.
constexpr int kMaxStderrLines = 800;

std::vector<std::string> quick_sets(double episode_s) {
  return {"--set", "console.robot=planar", "--set", "game.variant=asymmetric",
          "--set", "game.episode_s=" + std::to_string(episode_s), "--set", "console.countdown_s=0.1",
          "--set", "console.finished_hold_s=0.1", "--set", "twin.human_strategy=intercept"};
}

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

bool has_config_key(const std::string& key) {
  auto r = test::run("config keys");
  return r.code == 0 && r.out.find(key) != std::string::npos;
}

// Raw LCM encoding of an ESTOP whose sender holds a NUL byte (the generated
// encoder cannot write one) and whose HMAC is 32 bytes of garbage (so the
// console tries to verify it), with the announced session.
std::vector<uint8_t> estop_with_nul_sender(int64_t session) {
  s2c_lcm::operator_cmd_t c{};
  c.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                std::chrono::system_clock::now().time_since_epoch())
                .count();
  c.session_id = session;
  c.seq = c.utime;
  c.sender = "PLACEHOLDER";  // 11 bytes, replaced below
  c.command = operator_cmd_t::ESTOP;
  c.hmac.assign(32, 0x5a);
  c.nhmac = 32;
  auto b = comm::encode(c);
  const std::string nul("op\0estop!!!", 11);
  auto at = std::search(b.begin(), b.end(), c.sender.begin(), c.sender.end());
  std::copy(nul.begin(), nul.end(), at);
  return b;
}

struct ChannelCheck {
  int logs = 0, partial = 0;
  std::vector<std::string> foreign;  // "file: channel"
  std::vector<std::string> too_big;  // "file: bytes"
};

ChannelCheck check_logs(const fs::path& dir, double cap_mb) {
  ChannelCheck c;
  if (!fs::exists(dir)) return c;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string p = e.path().string();
    if (p.size() > 8 && p.substr(p.size() - 8) == ".partial") {
      ++c.partial;
      continue;
    }
    if (e.path().extension() != ".lcmlog") continue;
    ++c.logs;
    if (cap_mb > 0 && double(e.file_size()) > cap_mb * 1024 * 1024 * 1.05)
      c.too_big.push_back(p + ": " + std::to_string(e.file_size()) + " bytes");
    std::map<std::string, int> seen;
    try {
      comm::LogReader r(p);
      while (auto ev = r.next())
        if (comm::channel_type(ev->channel).empty()) ++seen[ev->channel];
    } catch (const std::exception& ex) {
      c.foreign.push_back(p + ": unreadable (" + ex.what() + ")");
    }
    if (!seen.empty()) {
      std::string f = p + ":";
      for (const auto& [ch, n] : seen) f += " " + printable(ch, 40) + " x" + std::to_string(n);
      c.foreign.push_back(f);
    }
  }
  return c;
}

// Every stored round of the session against the ROUND_EVENTs seen on the bus.
void expect_store_matches_events(const std::string& store, int64_t session,
                                 const std::vector<Observer::At<round_event_t>>& events, int* finished_out) {
  trial::TrialStore s(store, trial::StoreMode::tool);
  trial::RoundFilter f;
  f.session = session;
  auto rounds = s.rounds(f);
  std::map<int64_t, const round_event_t*> terminal;
  for (const auto& e : events)
    if (e.m.session_id == session && (e.m.kind == round_event_t::FINISHED || e.m.kind == round_event_t::ABORTED))
      terminal[e.m.round_id] = &e.m;
  int finished = 0;
  for (const auto& r : rounds) {
    auto it = terminal.find(r.id);
    if (it == terminal.end()) {
      ADD_FAILURE() << "round " << r.id << " (" << trial::to_string(r.state)
                    << ") is in the store but no FINISHED/ABORTED event was seen";
      continue;
    }
    const auto& ev = *it->second;
    if (ev.kind == round_event_t::FINISHED) {
      ++finished;
      EXPECT_EQ(r.state, trial::RoundState::finished) << "round " << r.id;
      EXPECT_EQ(r.winner, ev.winner) << "round " << r.id;
      EXPECT_EQ(r.cause, ev.cause) << "round " << r.id;
      EXPECT_EQ(r.interventions, ev.interventions) << "round " << r.id;
    } else {
      EXPECT_EQ(r.state, trial::RoundState::aborted) << "round " << r.id;
      EXPECT_EQ(r.aborted_reason, ev.reason) << "round " << r.id;
    }
    int stale = 0;
    for (const auto& a : s.annotations(r.id)) stale += a.text.find(test::kStaleText) != std::string::npos;
    EXPECT_EQ(stale, 0) << "round " << r.id << " was annotated by stale signed commands";
  }
  for (const auto& [id, ev] : terminal) {
    bool stored = std::any_of(rounds.begin(), rounds.end(), [&](const trial::RoundRecord& r) { return r.id == id; });
    EXPECT_TRUE(stored) << "round " << id << " announced " << (ev->kind == round_event_t::FINISHED ? "FINISHED" : "ABORTED")
                        << " is not in the store";
  }
  if (finished_out) *finished_out = finished;
}

void expect_clean_stderr(const std::string& err) {
  EXPECT_LE(count_lines(err), kMaxStderrLines) << "stderr is not rate-limited:\n" << printable(err);
  EXPECT_EQ(err.find('\x1b'), std::string::npos) << "a peer's ESC byte reached stderr:\n" << printable(err);
  EXPECT_EQ(err.find('\0'), std::string::npos) << "a NUL byte reached stderr:\n" << printable(err);
  EXPECT_EQ(err.find('\r'), std::string::npos) << "a peer's CR reached stderr:\n" << printable(err);
  // A peer's newline must not start a line of its own (forged log lines).
  EXPECT_EQ(err.find("\nconsole: e-stop cleared"), std::string::npos) << printable(err);
}

std::string summary(const std::map<std::string, int64_t>& counts) {
  std::string s;
  for (const auto& [k, n] : counts) s += k + "=" + std::to_string(n) + " ";
  return s;
}

}  // namespace

TEST(ConsoleHostile, RoundsUnderThirtySecondsOfHostileTraffic) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  auto dir = temp_dir("s2c_hostile_");
  const std::string store = (dir / "trials.db").string();
  const std::string keyf = (dir / "console.key").string();
  {
    std::ofstream k(keyf);
    k << "00112233445566778899aabbccddeeff0123456789abcdef0011223344556677\n";
  }
  ::chmod(keyf.c_str(), 0600);
  const bool log_cap = has_config_key(kLogCapKey);
  EXPECT_TRUE(log_cap) << kLogCapKey << " is not a config key yet (`s2c config keys`): round logs have no size cap";

  auto sets = quick_sets(2.0);
  auto csets = cat(sets, {"--set", "console.key_file=" + keyf});
  if (log_cap) csets = cat(csets, {"--set", std::string(kLogCapKey) + "=" + std::to_string(kLogCapMb)});
  Child twin(cat({"twin", "--lcm", kUrl}, sets), (dir / "twin").string());
  Child con(cat({"console", "--external-twin", "--lcm", kUrl, "--store", store}, csets), (dir / "console").string());
  Observer ui(kUrl);
  ASSERT_TRUE(wait_until([&] { return ui.links_fresh(); }, 30)) << con.err() << twin.err();
  const int64_t session = ui.session();
  ASSERT_TRUE(ui.last_status()->hmac_required);

  test::HostileOptions ho;
  ho.url = kUrl;
  ho.duration_s = kAttackS;
  ho.rate_hz = kAttackHz;
  ho.max_messages = int64_t(kAttackS * kAttackHz * 1.1);
  ho.key = comm::HmacKey::from_file(keyf);
  ho.genuine_sender = "live-op";
  test::HostilePublisher hp(ho);
  const int64_t attack_start = mono_us();
  hp.start();

  int ctl_n = 0;
  std::string ctl_failed;  // what the failed ctl calls printed
  auto ctl = [&](std::vector<std::string> args) {
    std::vector<std::string> a = {"ctl"};
    a.insert(a.end(), args.begin(), args.end());
    a = cat(a, {"--lcm", kUrl, "--key", keyf, "--sender", "live-op", "--timeout", "5"});
    const std::string base = (dir / ("ctl_" + std::to_string(++ctl_n))).string();
    const int rc = run_s2c(a, base);
    if (rc != 0) ctl_failed += args[0] + " (exit " + std::to_string(rc) + "): " + slurp(base + ".out") + slurp(base + ".err");
    return rc;
  };

  int arms = 0, arm_failures = 0;
  bool estopped = false;
  int64_t t_estop = 0, t_reset = 0;
  int reset_rc = -1;
  while (mono_us() - attack_start < int64_t((kAttackS - 4) * 1e6)) {
    const int64_t t_arm = mono_us();
    ++arms;
    if (ctl({"arm", "--role", "attacker", "--method", "goal"}) != 0 || ctl({"start"}) != 0) {
      ++arm_failures;
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      continue;
    }
    if (!estopped && t_arm - attack_start > int64_t(kEstopAfterS * 1e6)) {
      // E-stop mid-round, under attack: unsigned, a NUL byte in the sender.
      wait_until([&] { return ui.event_after(round_event_t::STARTED, t_arm).has_value(); }, 5);
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      auto b = estop_with_nul_sender(session);
      t_estop = mono_us();
      ui.bus().publish_raw(comm::channel::kOperatorCmd, b.data(), b.size());
      hp.set_estop_window(true);  // forged resets from now on
      std::this_thread::sleep_for(std::chrono::duration<double>(kEstopHoldS));
      // Forged e-stops would (rightly) e-stop again after the reset: the
      // forger stops sending them, and what it sent drains, first.
      hp.set_estop_window(false);
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      t_reset = mono_us();
      reset_rc = ctl({"reset-estop"});
      estopped = true;
      continue;
    }
    wait_until([&] {
      return ui.event_after(round_event_t::FINISHED, t_arm) || ui.event_after(round_event_t::ABORTED, t_arm);
    }, 10);
  }
  hp.join();
  const int64_t attack_end = mono_us();
  // Let the last round end, then stop the console as an operator would.
  wait_until([&] {
    auto s = ui.last_status();
    return s && s->state != std::string("running") && s->state != std::string("countdown");
  }, 10);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const int con_rc = con.stop(SIGINT);
  const int twin_rc = twin.stop(SIGTERM);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  const auto counts = hp.counts();
  const auto cmds = ui.cmds();
  const auto events = ui.events();
  const auto statuses = ui.statuses();
  const auto states = ui.states();
  const std::string err = con.err();
  std::printf("hostile: %lld messages (%.1f MB) in %.1f s: %s\n", (long long)hp.total(), hp.bytes() / 1e6,
              hp.elapsed_s(), summary(counts).c_str());

  // The attack ran, bounded.
  EXPECT_GE(hp.elapsed_s(), 30.0);
  EXPECT_GE(hp.total(), int64_t(0.5 * 30 * kAttackHz)) << "the publisher fell far behind its rate";
  EXPECT_LE(hp.total(), ho.max_messages);
  for (const char* k : {"garbage", "truncated", "wrong_fingerprint", "absurd_length", "forged_cmd", "replayed_cmd",
                        "stale_signed", "signed_nul", "bad_robot_state", "tracker_future", "tracker_past",
                        "bad_tracker", "unknown_channel", "forged_reset_estop"})
    EXPECT_GT(counts.count(k) ? counts.at(k) : 0, 0) << k;

  // Clean shutdown.
  EXPECT_EQ(con_rc, 0) << printable(err);
  EXPECT_EQ(twin_rc, 0) << printable(twin.err());

  // Ticks kept their budget (CONSOLE_STATUS windows wholly inside the attack).
  std::vector<double> p99;
  int64_t overruns_max = 0;
  for (const auto& s : statuses)
    if (s.t > attack_start + 1'000'000 && s.t <= attack_end) {
      p99.push_back(s.m.tick_p99_us);
      overruns_max = std::max<int64_t>(overruns_max, s.m.overruns);
    }
  ASSERT_GE(p99.size(), 20u) << "CONSOLE_STATUS did not keep coming at 1 Hz under attack";
  std::vector<double> sorted = p99;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double over = double(std::count_if(p99.begin(), p99.end(), [](double v) { return v > kP99BudgetUs; })) /
                      double(p99.size());
  std::printf("hostile: tick p99 per 1 s window under attack: median %.0f us, max %.0f us, %zu windows, "
              "%.0f%% over %.0f us; overruns %lld\n",
              median, sorted.back(), p99.size(), 100 * over, kP99BudgetUs, (long long)overruns_max);
  EXPECT_LT(median, kP99MedianUs);
  EXPECT_LE(over, kP99OverBudgetShare);

  // ROBOT_CMD kept flowing at the control rate through the attack.
  const double cmd_hz = Observer::rate(cmds, attack_start, attack_end);
  EXPECT_GT(cmd_hz, 45.0);
  int64_t max_gap = 0;
  for (size_t i = 1; i < cmds.size(); ++i)
    if (cmds[i].t > attack_start && cmds[i].t < attack_end) max_gap = std::max(max_gap, cmds[i].t - cmds[i - 1].t);
  EXPECT_LT(max_gap, 250'000) << "ROBOT_CMD paused for " << max_gap / 1000 << " ms";

  // Rounds were played.
  int finished = 0;
  expect_store_matches_events(store, session, events, &finished);
  std::printf("hostile: %d arms (%d refused or unanswered), %d rounds finished, ROBOT_CMD %.1f Hz, max gap %lld ms\n",
              arms, arm_failures, finished, cmd_hz, (long long)(max_gap / 1000));
  EXPECT_GE(finished, 3);
  EXPECT_LE(arm_failures, 2) << "signed ctl commands were refused or unanswered under attack:\n"
                             << printable(ctl_failed);

  // The e-stop latched under attack: every ROBOT_CMD from one tick after it
  // until the signed reset is MODE_STOP, whatever the forged resets said.
  ASSERT_TRUE(estopped) << "no round started after " << kEstopAfterS << " s to e-stop";
  {
    int stops = 0, others = 0;
    int64_t first_stop = -1;
    for (const auto& c : cmds) {
      if (c.t <= t_estop) continue;
      if (c.m.mode == robot_cmd_t::MODE_STOP && first_stop < 0) first_stop = c.t;
      if (c.t > t_estop + 60'000 && c.t < t_reset) (c.m.mode == robot_cmd_t::MODE_STOP ? stops : others) += 1;
    }
    EXPECT_GE(first_stop, 0) << "no MODE_STOP after the e-stop";
    if (first_stop >= 0) {
      EXPECT_LT(first_stop - t_estop, 60'000) << "the first MODE_STOP came late";
    }
    EXPECT_EQ(others, 0) << "ROBOT_CMDs other than MODE_STOP while e-stopped (" << stops << " stops)";
    EXPECT_GE(stops, int(0.7 * kEstopHoldS * 50));
    bool estop_event = false, status_estop = false, status_after_reset = false;
    for (const auto& e : events) estop_event |= e.t > t_estop && e.t < t_reset && e.m.kind == round_event_t::ESTOP;
    for (const auto& s : statuses) {
      status_estop |= s.t > t_estop && s.t < t_reset && s.m.state == std::string("estop");
      if (s.t > t_estop + 100'000 && s.t < t_reset) {
        EXPECT_EQ(s.m.state, std::string("estop")) << "the e-stop did not hold";
      }
      status_after_reset |= s.t > t_reset && s.m.state != std::string("estop");
    }
    EXPECT_TRUE(estop_event) << "no ESTOP ROUND_EVENT";
    EXPECT_TRUE(status_estop) << "CONSOLE_STATUS never said estop";
    EXPECT_EQ(reset_rc, 0) << "the signed RESET_ESTOP was not accepted";
    EXPECT_TRUE(status_after_reset) << "the console stayed e-stopped after the signed reset";
  }

  // Signed but stale, or signed with a NUL byte: never acted on.
  EXPECT_EQ(std::count_if(events.begin(), events.end(),
                          [](const auto& e) { return e.m.reason.find(test::kStaleText) != std::string::npos; }),
            0)
      << "stale signed ANNOTATEs were accepted";

  // The velocity estimate survived future-dated tracker poses: the goal-bound
  // attacker and the intercepting human move in every longer round.
  {
    std::map<int32_t, std::pair<int, double>> robot, human;  // round -> (running ticks, max speed)
    for (const auto& s : states)
      if (s.t > attack_start + 1'000'000 && s.t < attack_end && s.m.phase == s2c_lcm::trial_state_t::PHASE_RUNNING) {
        auto& r = robot[s.m.round_id];
        ++r.first;
        r.second = std::max(r.second, s.m.robot_speed);
        auto& h = human[s.m.round_id];
        ++h.first;
        h.second = std::max(h.second, s.m.human_speed);
      }
    int rounds = 0;
    for (const auto& [id, r] : robot) {
      if (r.first < 25) continue;
      ++rounds;
      EXPECT_GT(r.second, 0.1) << "round " << id << ": the robot's velocity estimate stayed at " << r.second;
      EXPECT_GT(human[id].second, 0.1) << "round " << id << ": the human's velocity estimate stayed at "
                                       << human[id].second;
    }
    EXPECT_GE(rounds, 2);
  }

  // Round logs: complete, only the project's channels, within the cap.
  auto logs = check_logs(dir / "logs", log_cap ? kLogCapMb : 0);
  EXPECT_GE(logs.logs, 3);
  EXPECT_EQ(logs.partial, 0) << "a .partial log was left";
  if (!logs.foreign.empty()) {
    ADD_FAILURE() << logs.foreign.size() << " round log(s) record channels that are not the project's, e.g. "
                  << logs.foreign.front();
  }
  for (const auto& f : logs.too_big) ADD_FAILURE() << "round log over the cap: " << f;

  expect_clean_stderr(err);
}

// Without a key, a command from the announced session reaches the handlers:
// an ABORT whose text holds a NUL byte (and the rest of the hostile mix)
// must not break the round, its store row, or the console's exit.
TEST(ConsoleHostile, NulStringsWithoutKeyNeverBreakTheConsoleOrItsShutdown) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  auto dir = temp_dir("s2c_hostile_");
  const std::string store = (dir / "trials.db").string();
  auto sets = quick_sets(3.0);
  Child twin(cat({"twin", "--lcm", kUrl}, sets), (dir / "twin").string());
  Child con(cat({"console", "--external-twin", "--lcm", kUrl, "--store", store, "--auto", "attacker:goal"}, sets),
            (dir / "console").string());
  Observer ui(kUrl);
  ASSERT_TRUE(wait_until([&] { return ui.links_fresh(); }, 30)) << con.err();
  const int64_t session = ui.session();

  test::HostileOptions ho;
  ho.url = kUrl;
  ho.duration_s = 8;
  ho.rate_hz = 500;
  ho.seed = 99;
  test::HostilePublisher hp(ho);
  hp.start();
  // An ABORT with a NUL byte in its text during each of a few running rounds.
  int sent = 0;
  int64_t after = mono_us();
  for (int i = 0; i < 3; ++i) {
    auto st = ui.event_after(round_event_t::STARTED, after);
    if (!wait_until([&] { return (st = ui.event_after(round_event_t::STARTED, after)).has_value(); }, 8)) break;
    after = st->t;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    s2c_lcm::operator_cmd_t c{};
    c.utime = c.seq = std::chrono::duration_cast<std::chrono::microseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
    c.session_id = session;
    c.sender = "nul-test";
    c.command = operator_cmd_t::ABORT;
    c.text = "XXXXXXXX";
    auto b = comm::encode(c);
    auto at = std::search(b.begin(), b.end(), c.text.begin(), c.text.end());
    const std::string nul("ab\0rt\x1b[2J", 10);
    // keep the encoded length: 8 bytes of text -> overwrite with 8 of the NUL string
    std::copy(nul.begin(), nul.begin() + 8, at);
    ui.bus().publish_raw(comm::channel::kOperatorCmd, b.data(), b.size());
    ++sent;
  }
  hp.join();
  EXPECT_GE(sent, 2);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  // The loop is still alive: TRIAL_STATE and ROBOT_CMD in the last second.
  const int64_t now = mono_us();
  EXPECT_GT(Observer::rate(ui.states(), now - 1'000'000, now), 40.0);
  EXPECT_GT(Observer::rate(ui.cmds(), now - 1'000'000, now), 40.0);
  const int con_rc = con.stop(SIGTERM);
  EXPECT_EQ(twin.stop(SIGTERM), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::string err = con.err();
  EXPECT_EQ(con_rc, 0) << printable(err);
  expect_store_matches_events(store, session, ui.events(), nullptr);
  EXPECT_EQ(check_logs(dir / "logs", 0).partial, 0);
  expect_clean_stderr(err);
  std::printf("hostile (no key): %lld messages in %.1f s: %s\n", (long long)hp.total(), hp.elapsed_s(),
              summary(hp.counts()).c_str());
}
