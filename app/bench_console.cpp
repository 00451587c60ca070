// `s2c bench console`: the console's control tick in a live round — input
// dispatch and estimation (one ROBOT_STATE and two TRACKER_POSE decoded,
// checked and filtered), observation, task policy, Q-CBF safety filter,
// ROBOT_CMD and TRIAL_STATE published, referee, the round's LCM log — for a
// go2 with networks of the deployed sizes (random weights, a synthetic
// deploy folder), over memq://. Measured per tick: median, 99th percentile
// and maximum, with and without a UI subscribed to TRIAL_STATE at full rate
// (in-process, so decoding it for the UI lands on the loop's thread and is
// counted). Reference in the same run: the bare policy + filter calls.
// Goal: 99th percentile under 2 ms.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/bench.h"
#include "app/config.h"
#include "backend/comm/bus.h"
#include "backend/console/console.h"
#include "backend/console/synthetic.h"
#include "backend/sim/observation.h"
#include "backend/sim/robots/registry.h"
#include "backend/trial/store.h"

namespace s2c::app {
namespace {
namespace fs = std::filesystem;

struct ConsoleBenchOptions {
  std::string robot = "go2";
  std::string method = "synthetic";
};
ConsoleBenchOptions g_opt;

int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A console in a running round, fed synthetic sensor data.
class Rig {
 public:
  explicit Rig(bool ui) : dir_(fs::temp_directory_path() / ("s2c_bench_console_" + std::to_string(::getpid()))) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    Config c;
    c.game.variant = "asymmetric";
    c.game.episode_s = 3600;
    c.console.robot = g_opt.robot;
    c.console.countdown_s = 0;
    c.console.stand_up_s = 0;  // no driver to wait for
    c.console.watchdog_ms = 10000;
    c.console.deploy_dir = (dir_ / "deploy").string();
    auto robot = sim::make_robot_model(c.console.robot, c.sim.robots);
    auto opp = sim::make_robot_model(c.console.opponent, c.sim.robots);
    console::MethodContext ctx;
    ctx.robot = c.console.robot;
    ctx.opponent = c.console.opponent;
    ctx.variant = c.game.variant;
    ctx.policy_obs_dim = sim::policy_obs_dim(*robot);
    ctx.filter_obs_dim = sim::filter_obs_dim(*robot);
    ctx.action_dim = robot->action_dim();
    ctx.opponent_action_dim = opp->action_dim();
    console::write_synthetic_deploy(c.console.deploy_dir, ctx, 7);
    joints_ = robot->joint_dim();
    bus_ = std::make_unique<comm::Bus>("memq://");
    store_ = std::make_unique<trial::TrialStore>((dir_ / "trials.db").string());
    console::ConsoleSetup s;
    s.console = c.console;
    s.rules = c.game;
    s.sim = c.sim;
    s.filter = c.filter;
    s.store_path = (dir_ / "trials.db").string();
    s.twin = true;
    con_ = std::make_unique<console::Console>(s, *bus_, *store_);
    if (ui)
      bus_->subscribe<s2c_lcm::trial_state_t>(comm::channel::kTrialState,
                                              [this](const s2c_lcm::trial_state_t& m, const comm::MessageInfo&) {
                                                ui_seen_ += m.tick >= 0;
                                              });
    spawn_ = {c.game.spawn(0), c.game.spawn(1)};
    start_round();
  }
  ~Rig() {
    con_.reset();
    store_.reset();
    bus_.reset();
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  void feed(int64_t k) {
    s2c_lcm::robot_state_t st{};
    st.utime = wall_us();
    st.tick = k;
    st.quaternion[0] = 1;
    st.accelerometer[2] = 9.81f;
    const double pose[12] = {0.1, 0.8, -1.5, -0.1, 0.8, -1.5, 0.1, 1.0, -1.5, -0.1, 1.0, -1.5};
    for (int i = 0; i < 12 && i < joints_; ++i) st.q[i] = float(pose[i] + 0.01 * std::sin(0.1 * double(k) + i));
    for (int l = 0; l < 4; ++l) st.foot_force[l] = 40;
    bus_->publish(comm::channel::kRobotState, st);
    for (int p = 0; p < 2; ++p) {
      s2c_lcm::tracker_pose_t tp{};
      tp.utime = st.utime;
      tp.tracker_id = p == 0 ? "robot" : "human";
      // A slow drift toward each other keeps the filter's opponent block live.
      double drift = 0.3 * std::sin(1e-3 * double(k));
      tp.position[0] = float(spawn_[size_t(p)].x + (p == 0 ? drift : -drift));
      tp.position[1] = float(spawn_[size_t(p)].y);
      tp.position[2] = p == 0 ? 0.3f : 0.9f;
      tp.orientation[0] = float(std::cos(0.5 * spawn_[size_t(p)].yaw));
      tp.orientation[3] = float(std::sin(0.5 * spawn_[size_t(p)].yaw));
      tp.valid = true;
      bus_->publish(comm::channel::kTrackerPose, tp);
    }
  }

  // Dispatch the inputs (and last tick's outputs, to the log and any UI), then tick.
  void cycle() {
    bus_->drain();
    con_->tick(comm::Bus::monotonic_us());
  }

  void start_round() {
    for (int k = 0; k < 5; ++k) {
      feed(k);
      cycle();
    }
    send(s2c_lcm::operator_cmd_t::ARM);
    send(s2c_lcm::operator_cmd_t::START);
    for (int k = 0; k < 20 || (!running() && k < 1000); ++k) {  // warm-up: workspaces sized, log open
      feed(k);
      cycle();
    }
    if (!running()) throw std::runtime_error("bench console: the round did not start");
  }
  bool running() const { return con_->phase() == console::Phase::running; }
  console::Console& console() { return *con_; }

 private:
  void send(int8_t command) {
    s2c_lcm::operator_cmd_t c{};
    c.utime = wall_us();
    c.session_id = con_->session_id();
    c.seq = ++seq_;
    c.sender = "bench";
    c.command = command;
    c.role = "attacker";
    c.method = g_opt.method;
    bus_->publish(comm::channel::kOperatorCmd, c);
  }
  fs::path dir_;
  std::unique_ptr<comm::Bus> bus_;
  std::unique_ptr<trial::TrialStore> store_;
  std::unique_ptr<console::Console> con_;
  std::array<game::Pose2, 2> spawn_;
  int joints_ = 12;
  int64_t seq_ = 0;
  int64_t ui_seen_ = 0;
};

// Per-call wall-clock and thread-CPU nanoseconds -> p50/p99/max counters
// (wall: what the loop sees, preemption by other processes included; CPU:
// the work itself).
struct Samples {
  std::vector<int64_t> wall, cpu;
  Samples() {
    wall.reserve(1 << 16);
    cpu.reserve(1 << 16);
  }
  template <class F>
  void time(F&& f) {
    timespec c0, c1;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
    auto t0 = std::chrono::steady_clock::now();
    f();
    auto t1 = std::chrono::steady_clock::now();
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
    wall.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count());
    cpu.push_back((c1.tv_sec - c0.tv_sec) * 1'000'000'000LL + (c1.tv_nsec - c0.tv_nsec));
  }
  void report(benchmark::State& st) {
    auto put = [&](std::vector<int64_t>& ns, const std::string& p) {
      if (ns.empty()) return;
      std::sort(ns.begin(), ns.end());
      auto at = [&](double q) { return double(ns[std::min(ns.size() - 1, size_t(q * double(ns.size())))]) * 1e-3; };
      st.counters[p + "p50_us"] = at(0.5);
      st.counters[p + "p99_us"] = at(0.99);
      st.counters[p + "max_us"] = double(ns.back()) * 1e-3;
    };
    put(wall, "");
    put(cpu, "cpu_");
  }
};

void tick(benchmark::State& st) {
  Rig rig(st.range(0) != 0);
  Samples s;
  int64_t k = 100;
  for (auto _ : st) {
    st.PauseTiming();
    if (!rig.running()) rig.start_round();
    rig.feed(++k);
    st.ResumeTiming();
    s.time([&] { rig.cycle(); });
  }
  s.report(st);
}

// The reference: the controller's bare policy + filter calls on the last observation.
void policy_filter(benchmark::State& st) {
  Rig rig(false);
  rig.feed(1);
  rig.cycle();
  auto& ctl = rig.console().controller();
  Samples s;
  for (auto _ : st) {
    s.time([&] {
      ctl.propose_and_filter();
      benchmark::ClobberMemory();
    });
  }
  s.report(st);
}

double counter(const BenchResult* r, const char* k) {
  if (!r) return -1;
  auto it = r->counters.find(k);
  return it == r->counters.end() ? -1 : it->second;
}

void summarize(const BenchResults& res) {
  std::printf("\nconsole summary: robot %s, method %s (random weights of the deployed sizes), memq://\n",
              g_opt.robot.c_str(), g_opt.method.c_str());
  std::printf("  %-44s %-32s %s\n", "", "wall clock: median  p99  max", "thread CPU: median  p99");
  auto line = [&](const char* what, const BenchResult* r, bool goal) {
    if (!r) return;
    double p99 = counter(r, "p99_us");
    std::printf("  %-44s %7.1f %7.1f %9.1f us    %7.1f %7.1f us", what, counter(r, "p50_us"), p99,
                counter(r, "max_us"), counter(r, "cpu_p50_us"), counter(r, "cpu_p99_us"));
    if (goal) std::printf("  goal p99 < 2 ms %s", p99 >= 0 && p99 < 2000 ? "met" : "MISS");
    std::printf("\n");
  };
  line("control tick, no UI", find_result(res, "console/tick/ui:0"), true);
  line("control tick + a UI subscribed at full rate", find_result(res, "console/tick/ui:1"), true);
  line("reference: bare policy + filter call", find_result(res, "console/policy_filter"), false);
  std::printf("  (wall-clock percentiles include preemption by other processes on this machine; the\n"
              "   thread-CPU ones are the tick's own work)\n");
}

}  // namespace

BenchSuite bench_console() {
  BenchSuite s;
  s.name = "console";
  s.help = "Console control tick (estimation + policy + filter + publish): median and p99, with/without a UI";
  s.details =
      "Measures one 50 Hz control tick of `s2c console` in a live round (inputs dispatched and estimated, "
      "observation, task policy, safety filter, ROBOT_CMD + TRIAL_STATE, referee, round log) with and "
      "without a UI subscribed to TRIAL_STATE, and the bare policy + filter call as the reference. "
      "Goal: p99 < 2 ms.";
  s.add_options = [](CLI::App& cmd) {
    cmd.add_option("--robot", g_opt.robot, "robot model: go2 | planar")
        ->check(CLI::IsMember({"go2", "planar"}))
        ->capture_default_str();
    cmd.add_option("--method", g_opt.method, "synthetic (Q-CBF filter) | synthetic-raw (identity)")
        ->check(CLI::IsMember({"synthetic", "synthetic-raw"}))
        ->capture_default_str();
  };
  s.register_benchmarks = [] {
    benchmark::RegisterBenchmark("console/tick", tick)->ArgName("ui")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark("console/policy_filter", policy_filter)->Unit(benchmark::kMicrosecond);
  };
  s.summarize = summarize;
  return s;
}

}  // namespace s2c::app
