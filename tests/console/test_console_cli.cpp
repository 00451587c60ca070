// `s2c console`, `s2c twin` and `s2c deploy` as processes: bad input (one
// line, exit 2, nothing written), crash recovery after kill -9 mid-round, a
// deploy folder assembled from checkpoints and played, and (label `lcm`,
// inside tests/tools/lcm-netns) console and twin as separate processes over
// udpm:// with this test as the UI.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "backend/comm/bus.h"
#include "backend/comm/log.h"
#include "backend/console/synthetic.h"
#include "backend/sim/observation.h"
#include "backend/sim/robots/registry.h"
#include "backend/trial/store.h"
#include "tests/app/cli.h"
#include "tests/tools/netns.h"

extern char** environ;

using namespace s2c;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto d = fs::temp_directory_path() /
           ("s2c_console_cli_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

bool wait_until(const std::function<bool()>& pred, double timeout_s) {
  auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return pred();
}

// A child `s2c` process with its output in a file.
struct Child {
  pid_t pid = -1;
  std::string log;
  Child(const std::vector<std::string>& args, const std::string& log_path) : log(log_path) {
    std::vector<std::string> a = {S2C_EXE};
    a.insert(a.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
  // Signals and waits; returns the exit code (128 + signal when killed).
  int stop(int sig, double timeout_s = 20) {
    if (pid <= 0) return -1;
    ::kill(pid, sig);
    int st = 0;
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (::waitpid(pid, &st, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > end) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &st, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    pid = -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  }
  std::string output() const {
    std::ifstream in(log);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
};

// Quick rounds: a planar robot, the asymmetric game, short rounds.
std::vector<std::string> quick_sets(double episode_s = 2.0) {
  return {"--set", "console.robot=planar", "--set", "game.variant=asymmetric",
          "--set", "game.episode_s=" + std::to_string(episode_s), "--set", "console.countdown_s=0.1",
          "--set", "console.finished_hold_s=0.1", "--set", "twin.human_strategy=intercept"};
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : " ") + x;
  return s;
}

std::vector<trial::RoundRecord> rounds_of(const std::string& store) {
  try {
    trial::TrialStore s(store, trial::StoreMode::tool);
    return s.rounds();
  } catch (const std::exception&) {
    return {};
  }
}

}  // namespace

TEST(ConsoleCli, BadInputIsOneLineAndExitCode2) {
  auto dir = temp_dir();
  const std::string store = (dir / "trials.db").string();
  struct Case {
    std::string args, needle;
  } cases[] = {
      {"console --lcm memq:// --store " + store + " --set console.deploy_dir=" + (dir / "none").string(),
       "manifest.json"},
      {"console --lcm memq:// --store " + store + " --set console.robot=planar", "console.robot"},
      {"console --lcm memq:// --store " + store + " --set console.control_hz=40", "console.control_hz"},
      {"console --lcm memq:// --store " + store + " --set console.no_such_key=1", "no_such_key"},
      {"console --lcm memq:// --store " + store + " --twin --auto attacker:fly " + join(quick_sets()),
       "console.auto_round"},
      {"console --lcm memq:// --store " + store + " --set console.key_file=" + (dir / "no.key").string(),
       "no.key"},
      // Hardware without a key: refused unless the operator says --allow-unsigned.
      {"console --lcm memq:// --store " + store, "console.key_file"},
      {"twin --lcm memq:// --set console.robot=planar --set twin.human=replay", "twin.replay_file"},
      {"twin --lcm memq:// --set twin.human_strategy=moonwalk", "moonwalk"},
      {"deploy --out " + (dir / "d").string() + " --method x=" + (dir / "nothing").string(), "nothing"},
      {"deploy --out " + (dir / "d").string() + " --method 'bad name'=" + dir.string(), "bad name"},
  };
  for (const auto& c : cases) {
    auto r = test::run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_EQ(test::lines(r.out), 1) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.needle), std::string::npos) << c.args << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(dir / "d"));
}

TEST(ConsoleCli, KillNineMidRoundThenRestartRecoversTheStore) {
  auto dir = temp_dir();
  const std::string store = (dir / "trials.db").string();
  std::vector<std::string> args = {"console", "--twin", "--lcm", "memq://", "--store", store, "--auto",
                                   "attacker:goal"};
  auto q = quick_sets(1.5);
  args.insert(args.end(), q.begin(), q.end());
  std::vector<trial::RoundRecord> before;
  {
    Child con(args, (dir / "console1.log").string());
    ASSERT_GT(con.pid, 0);
    // Wait for a finished round and the next one running, then kill. The
    // console is frozen (SIGSTOP) while the store is read, so the snapshot is
    // exactly the state it is killed in, however loaded the machine. (Reading
    // in tool mode while the console holds the store never recovers it; after
    // the kill a tool would, so the snapshot is taken before.)
    bool mid = wait_until([&] {
      ::kill(con.pid, SIGSTOP);
      before = rounds_of(store);
      bool done = false, running = false;
      for (const auto& r : before) {
        done = done || r.state == trial::RoundState::finished;
        running = running || (r.state == trial::RoundState::running && r.id >= 2);
      }
      if (done && running) return true;  // killed below, still frozen
      ::kill(con.pid, SIGCONT);
      return false;
    }, 60);
    ASSERT_TRUE(mid) << con.output();
    EXPECT_EQ(con.stop(SIGKILL), 128 + SIGKILL);
  }
  ASSERT_GE(before.size(), 2u);

  // Restart on the same store: it opens clean and marks the interrupted round.
  std::vector<std::string> again = {"console", "--twin", "--lcm", "memq://", "--store", store, "--duration", "0.5"};
  again.insert(again.end(), q.begin(), q.end());
  Child con2(again, (dir / "console2.log").string());
  EXPECT_EQ(con2.stop(0, 30) /* wait for --duration */, 0) << con2.output();
  EXPECT_NE(con2.output().find("recovered"), std::string::npos) << con2.output();

  trial::TrialStore s(store, trial::StoreMode::tool);
  auto after = s.rounds();
  ASSERT_EQ(after.size(), before.size());
  int aborted = 0;
  for (size_t i = 0; i < after.size(); ++i) {
    const auto& b = before[i];
    const auto& a = after[i];
    EXPECT_EQ(a.id, b.id);
    if (b.state == trial::RoundState::finished) {  // intact
      EXPECT_EQ(a.state, trial::RoundState::finished);
      EXPECT_EQ(a.winner, b.winner);
      EXPECT_EQ(a.cause, b.cause);
      EXPECT_EQ(a.hps, b.hps);
      EXPECT_TRUE(fs::exists(a.log_path)) << a.log_path;
    } else {
      EXPECT_TRUE(trial::is_live(b.state));
      EXPECT_EQ(a.state, trial::RoundState::aborted);
      EXPECT_EQ(a.aborted_reason, trial::kInterruptedReason);
      EXPECT_TRUE(fs::exists(a.log_path + ".partial")) << "the interrupted round's log stays partial";
      ++aborted;
    }
  }
  EXPECT_EQ(aborted, 1);
  EXPECT_EQ(s.sessions().size(), 2u);
}

TEST(ConsoleCli, DeployFolderFromCheckpointsPlaysInTheConsole) {
  auto dir = temp_dir();
  // Checkpoints as training would leave them: a policy file and a filter folder.
  auto robot = sim::make_robot_model("planar", sim::RobotsConfig{});
  auto opp = sim::make_robot_model("human", sim::RobotsConfig{});
  console::MethodContext ctx;
  ctx.robot = "planar";
  ctx.opponent = "human";
  ctx.variant = "asymmetric";
  ctx.policy_obs_dim = sim::policy_obs_dim(*robot);
  ctx.filter_obs_dim = sim::filter_obs_dim(*robot);
  ctx.action_dim = robot->action_dim();
  ctx.opponent_action_dim = opp->action_dim();
  console::write_synthetic_deploy((dir / "src").string(), ctx, 5);
  fs::create_directories(dir / "run_s2c");
  fs::copy_file(dir / "src/policies/synthetic.ckpt", dir / "run_s2c/selected.ckpt");
  const std::string deploy = (dir / "deploy").string();
  auto r = test::run("deploy --out " + deploy + " --filter " + (dir / "src/filter").string() +
                     " --filtered s2c=" + (dir / "run_s2c").string() + " --method nom=" +
                     (dir / "src/policies/synthetic.ckpt").string() + " --set console.robot=planar");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(deploy + "/manifest.json"));
  EXPECT_TRUE(fs::exists(deploy + "/filter/networks.ckpt"));
  EXPECT_TRUE(fs::exists(deploy + "/policies/s2c.ckpt"));
  auto man = console::read_manifest(deploy);
  ASSERT_EQ(man.methods.size(), 2u);
  EXPECT_EQ(man.robot, "planar");

  const std::string store = (dir / "trials.db").string();
  auto q = quick_sets(1.0);
  auto run = test::run("console --twin --lcm memq:// --store " + store + " --duration 4 --auto defender:s2c " +
                       join(q) + " --set console.deploy_dir=" + deploy);
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_NE(run.out.find("methods: nom s2c"), std::string::npos) << run.out;
  trial::TrialStore s(store, trial::StoreMode::tool);
  auto rs = s.rounds();
  ASSERT_FALSE(rs.empty());
  EXPECT_EQ(rs[0].method, "s2c");
  EXPECT_EQ(rs[0].role, "defender");
  EXPECT_EQ(rs[0].state, trial::RoundState::finished);
}

// ---------------------------------------------------------------- udpm://

namespace {
const char* kUdpm = test::kUdpmUrl;
}  // namespace

TEST(ConsoleUdpm, ConsoleAndTwinAsSeparateProcesses) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  auto dir = temp_dir();
  const std::string store = (dir / "trials.db").string();
  auto q = quick_sets(2.0);
  std::vector<std::string> targs = {"twin", "--lcm", kUdpm};
  targs.insert(targs.end(), q.begin(), q.end());
  std::vector<std::string> cargs = {"console", "--lcm", kUdpm, "--store", store, "--external-twin"};
  cargs.insert(cargs.end(), q.begin(), q.end());
  Child twin(targs, (dir / "twin.log").string());
  Child con(cargs, (dir / "console.log").string());

  // This test is the UI.
  comm::Bus ui(kUdpm);
  std::mutex mu;
  std::optional<s2c_lcm::console_status_t> status;
  std::vector<s2c_lcm::round_event_t> events;
  ui.subscribe<s2c_lcm::console_status_t>(comm::channel::kConsoleStatus,
                                          [&](const s2c_lcm::console_status_t& m, const comm::MessageInfo&) {
                                            std::lock_guard<std::mutex> l(mu);
                                            status = m;
                                          });
  ui.subscribe<s2c_lcm::round_event_t>(comm::channel::kRoundEvent,
                                       [&](const s2c_lcm::round_event_t& m, const comm::MessageInfo&) {
                                         std::lock_guard<std::mutex> l(mu);
                                         events.push_back(m);
                                       });
  ui.start_receive_thread();
  auto fresh_links = [&] {
    std::lock_guard<std::mutex> l(mu);
    if (!status) return false;
    int fresh = 0;
    for (const auto& k : status->links)
      if ((k.channel == comm::channel::kRobotState || k.channel == comm::channel::kTrackerPose) &&
          k.age_ms >= 0 && k.age_ms < 100)
        ++fresh;
    return fresh == 2;
  };
  ASSERT_TRUE(wait_until(fresh_links, 30)) << con.output() << twin.output();
  int64_t session;
  {
    std::lock_guard<std::mutex> l(mu);
    session = status->session_id;
  }
  auto find = [&](int8_t kind) -> std::optional<s2c_lcm::round_event_t> {
    std::lock_guard<std::mutex> l(mu);
    for (const auto& e : events)
      if (e.kind == kind) return e;
    return std::nullopt;
  };
  int64_t seq = 1;
  auto send = [&](int8_t command) {
    s2c_lcm::operator_cmd_t c{};
    c.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                  std::chrono::system_clock::now().time_since_epoch())
                  .count();  // inside the console's freshness window
    c.session_id = session;
    c.seq = ++seq;
    c.sender = "udpm-test";
    c.command = command;
    c.role = "attacker";
    c.method = "goal";
    ui.publish(comm::channel::kOperatorCmd, c);
  };
  // Datagrams can be lost: repeat ARM until it is acknowledged (later ones
  // are refused as ARM while armed would re-arm; stop once armed).
  ASSERT_TRUE(wait_until([&] {
    if (find(s2c_lcm::round_event_t::ARMED)) return true;
    send(s2c_lcm::operator_cmd_t::ARM);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    return find(s2c_lcm::round_event_t::ARMED).has_value();
  }, 20)) << con.output();
  ASSERT_TRUE(wait_until([&] {
    if (find(s2c_lcm::round_event_t::STARTED)) return true;
    send(s2c_lcm::operator_cmd_t::START);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    return find(s2c_lcm::round_event_t::STARTED).has_value();
  }, 20)) << con.output();
  ASSERT_TRUE(wait_until([&] { return find(s2c_lcm::round_event_t::FINISHED).has_value(); }, 30))
      << con.output();
  auto fin = *find(s2c_lcm::round_event_t::FINISHED);
  ui.stop_receive_thread();
  EXPECT_EQ(con.stop(SIGTERM), 0) << con.output();
  EXPECT_EQ(twin.stop(SIGTERM), 0) << twin.output();

  trial::TrialStore s(store, trial::StoreMode::tool);
  auto row = s.round(fin.round_id);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->state, trial::RoundState::finished);
  EXPECT_EQ(row->winner, fin.winner);
  EXPECT_EQ(row->cause, fin.cause);
  EXPECT_EQ(row->interventions, fin.interventions);
  EXPECT_NEAR(*row->duration_s, fin.duration_s, 1e-4);
  EXPECT_TRUE(fs::exists(row->log_path)) << row->log_path;
}

// The whole hardware path with the twin as the robot: console -> ROBOT_CMD ->
// `s2c go2-bridge` -> rt/lowcmd (DDS, CRC) -> `s2c twin --dds` -> rt/lowstate
// -> bridge -> ROBOT_STATE -> console; trackers and the human from the twin.
TEST(ConsoleUdpm, HardwarePathThroughGo2BridgeAndDdsTwin) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  auto dir = temp_dir();
  const std::string store = (dir / "trials.db").string();
  const std::vector<std::string> sets = {"--set", "game.variant=asymmetric", "--set", "game.episode_s=2",
                                         "--set", "console.countdown_s=0.3"};
  auto with = [&](std::vector<std::string> a) {
    a.insert(a.end(), sets.begin(), sets.end());
    return a;
  };
  comm::Bus ui(kUdpm);
  std::mutex mu;
  double min_z = 1e9, running = 0;
  ui.subscribe<s2c_lcm::trial_state_t>(comm::channel::kTrialState,
                                       [&](const s2c_lcm::trial_state_t& m, const comm::MessageInfo&) {
                                         if (m.phase != s2c_lcm::trial_state_t::PHASE_RUNNING) return;
                                         std::lock_guard<std::mutex> l(mu);
                                         min_z = std::min(min_z, double(m.robot.position[2]));
                                         ++running;
                                       });
  ui.start_receive_thread();
  Child twin(with({"twin", "--dds", "--iface", "lo", "--lcm", kUdpm}), (dir / "twin.log").string());
  Child bridge(with({"go2-bridge", "--iface", "lo", "--lcm", kUdpm}), (dir / "bridge.log").string());
  Child con(with({"console", "--external-twin", "--lcm", kUdpm, "--store", store, "--auto", "defender:stand"}),
            (dir / "console.log").string());
  bool finished = wait_until([&] {
    for (const auto& r : rounds_of(store))
      if (r.state == trial::RoundState::finished) return true;
    return false;
  }, 60);
  ui.stop_receive_thread();
  EXPECT_EQ(con.stop(SIGTERM), 0) << con.output();
  EXPECT_EQ(bridge.stop(SIGTERM), 0) << bridge.output();
  EXPECT_EQ(twin.stop(SIGTERM), 0) << twin.output();
  ASSERT_TRUE(finished) << con.output() << bridge.output() << twin.output();
  auto rs = rounds_of(store);
  EXPECT_EQ(rs[0].method, "stand");
  EXPECT_EQ(rs[0].state, trial::RoundState::finished);
  // The Go2 stood through the round: the driver obeyed the console's stand-up
  // and joint targets over DDS.
  std::lock_guard<std::mutex> l(mu);
  EXPECT_GT(running, 10);
  EXPECT_GT(min_z, 0.2) << "the robot sank while running";
  EXPECT_NE(bridge.output().find("0 refused"), std::string::npos) << bridge.output();
}
