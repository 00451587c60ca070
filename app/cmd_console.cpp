// `s2c console`: the operator console's backend — rounds of robot vs human at
// the control rate over LCM, recorded in the trial store; with --twin a
// simulated twin (hardware/twin) stands in for the robot, the trackers and
// the human on the same in-process bus.
#include <cstdio>
#include <fstream>
#include <sstream>

#include "app/commands.h"
#include "app/stop_signal.h"
#include "app/config.h"
#include "backend/base/error.h"
#include "backend/comm/bus.h"
#include "backend/console/console.h"
#include "backend/trial/store.h"
#include "hardware/twin/twin.h"

namespace s2c::app {
namespace {

struct ConsoleOptions {
  ConfigOptions cfg;
  std::string lcm, store;
  bool twin = false, external_twin = false, allow_unsigned = false;
  double duration = 0;
  std::string auto_round;
};

twin::TwinSetup twin_setup(const Config& c) {
  twin::TwinSetup t;
  t.twin = c.twin;
  t.rules = c.game;
  t.sim = c.sim;
  t.robot = c.console.robot;
  t.robot_tracker = c.console.robot_tracker;
  t.human_tracker = c.console.human_tracker;
  t.go2_bridge = c.go2_bridge;
  return t;
}

void run_console(const ConsoleOptions& o) {
  Config c;
  std::vector<std::string> flags;
  if (!o.auto_round.empty()) flags.push_back("console.auto_round=" + o.auto_round);
  if (o.allow_unsigned) flags.push_back("console.allow_unsigned=true");
  load_config(o.cfg, c, flags);
  if (o.duration < 0) throw_input("--duration", "duration", std::to_string(o.duration), "expected >= 0 seconds");
  if (o.lcm.empty()) throw_input("--lcm", "url", "", "expected an LCM URL (memq:// or udpm://...)");
  if (o.twin && o.lcm.rfind("memq://", 0) != 0 && o.lcm.rfind("udpm://", 0) != 0)
    throw_input("--lcm", "url", o.lcm, "--twin needs memq:// or udpm://");
  c.go2_bridge.validate(o.cfg.file.empty() ? "config" : o.cfg.file);

  comm::Bus bus(o.lcm);
  trial::TrialStore store(o.store, trial::StoreMode::console);
  console::ConsoleSetup s;
  s.console = c.console;
  s.rules = c.game;
  s.sim = c.sim;
  s.filter = c.filter;
  s.store_path = o.store;
  s.config_text = config::to_yaml(c, "s2c console: resolved configuration");
  s.twin = o.twin || o.external_twin;
  console::Console con(s, bus, store);
  std::unique_ptr<twin::Twin> tw;
  if (o.twin) tw = std::make_unique<twin::Twin>(twin_setup(c), bus);

  std::printf("s2c console: session %lld on %s, store %s%s\n", (long long)con.session_id(), o.lcm.c_str(),
              o.store.c_str(), o.twin ? ", simulated twin" : o.external_twin ? ", external twin" : "");
  std::printf("  robot %s, %s game, %.0f Hz, watchdog %.0f ms, %s\n", c.console.robot.c_str(),
              c.game.variant.c_str(), c.console.control_hz, c.console.watchdog_ms,
              c.console.key_file.empty() ? "no HMAC (session id only)" : "HMAC required");
  if (c.console.key_file.empty() && !s.twin)
    std::printf("  WARNING: operator commands are NOT authenticated (--allow-unsigned): anyone on this "
                "network can arm, start and reset the e-stop\n");
  std::string names;
  for (const auto& n : con.methods().names()) names += (names.empty() ? "" : " ") + n;
  std::printf("  methods: %s%s\n", names.c_str(),
              c.console.deploy_dir.empty() ? " (built-in)" : (" (" + c.console.deploy_dir + ")").c_str());
  if (!con.recovered_rounds().empty())
    std::printf("  recovered: %zu interrupted round(s) marked aborted\n", con.recovered_rounds().size());
  std::fflush(stdout);

  StopOnSignal stop;
  std::atomic<bool>& stop_flag = stop.flag();
  // The --duration timer; joined on every way out of this scope (an
  // exception from the loop must not leave a joinable thread behind).
  struct Timer {
    std::atomic<bool>& flag;
    std::thread t;
    ~Timer() {
      flag.store(true);
      if (t.joinable()) t.join();
    }
  } timer{stop_flag, {}};
  if (o.duration > 0)
    timer.t = std::thread([d = o.duration, &stop_flag] {
      auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(d);
      while (!stop_flag.load() && std::chrono::steady_clock::now() < end)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      stop_flag.store(true);
    });
  if (tw) tw->start();
  con.run(stop_flag);
  if (tw) tw->stop();
  const auto& k = con.counters();
  const auto t = con.timing(comm::Bus::monotonic_us());
  std::printf("s2c console: %lld ticks, %lld overruns; commands %lld accepted, %lld rejected; "
              "%lld watchdog trips, %lld e-stops; %lld io errors\n",
              (long long)k.ticks, (long long)t.overruns, (long long)k.commands_accepted,
              (long long)k.commands_rejected, (long long)k.watchdog_trips, (long long)k.estops,
              (long long)k.io_errors);
}

}  // namespace

void add_console_command(CLI::App& app) {
  static ConsoleOptions o;
  auto* cmd = app.add_subcommand(
      "console", "Run live rounds (robot vs human) at the control rate over LCM, recorded in a trial store");
  add_config_options(cmd, o.cfg, "console, game, sim, filter and twin settings");
  cmd->add_option("--lcm", o.lcm,
                  "LCM URL: memq:// (in-process, with --twin) or udpm://239.255.76.67:7667?ttl=0 "
                  "(development machines: only inside lcm-netns)")
      ->required();
  cmd->add_option("--store", o.store, "trial store (SQLite; created when missing)")->required();
  cmd->add_flag("--twin", o.twin, "run the simulated twin in-process on the same bus");
  cmd->add_flag("--external-twin", o.external_twin,
                "the robot and trackers are an `s2c twin` process (a twin session; allows console.robot planar)")
      ->excludes("--twin");
  cmd->add_option("--auto", o.auto_round,
                  "ROLE:METHOD: arm and start that round whenever idle (console.auto_round; demos, tests)");
  cmd->add_flag("--allow-unsigned", o.allow_unsigned,
                "hardware without console.key_file: accept unsigned operator commands "
                "(console.allow_unsigned; anyone on the network can then command the robot)");
  cmd->add_option("--duration", o.duration, "stop after this many seconds (0: until Ctrl-C)")
      ->capture_default_str();
  cmd->callback([] { run_console(o); });
}

}  // namespace s2c::app
