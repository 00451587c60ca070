// `s2c twin`: the simulated twin as its own process — a MuJoCo stand-in for
// the robot, the trackers and the human speaking the hardware messages over
// LCM (or, with --dds, the Go2's own DDS interface for `s2c go2-bridge`).
#include <cstdio>

#include "app/commands.h"
#include "app/stop_signal.h"
#include "app/config.h"
#include "backend/base/error.h"
#include "backend/comm/bus.h"
#include "hardware/twin/twin.h"

namespace s2c::app {
namespace {

struct TwinOptions {
  ConfigOptions cfg;
  std::string lcm;
  bool dds = false;
  bool sport = false;
  std::string iface = "lo";
  int domain = 0;
  double duration = 0;
};

void run_twin(const TwinOptions& o) {
  Config c;
  load_config(o.cfg, c);
  if (o.duration < 0) throw_input("--duration", "duration", std::to_string(o.duration), "expected >= 0 seconds");
  c.go2_bridge.validate(o.cfg.file.empty() ? "config" : o.cfg.file);
  twin::TwinSetup t;
  t.twin = c.twin;
  t.rules = c.game;
  t.sim = c.sim;
  t.robot = c.console.robot;
  t.robot_tracker = c.console.robot_tracker;
  t.human_tracker = c.console.human_tracker;
  t.go2_bridge = c.go2_bridge;
  t.dds = o.dds;
  t.sport = o.sport;
  t.dds_options = {o.iface, o.domain};
  comm::Bus bus(o.lcm);
  twin::Twin tw(t, bus);
  bus.start_receive_thread();
  const std::string dds_note =
      o.dds ? std::string(", robot on DDS (") + (o.sport ? "sport mode, " : "") + o.iface + ")" : "";
  std::printf("s2c twin: %s robot and a %s human on %s%s; trackers '%s', '%s' at %.0f Hz\n",
              t.robot.c_str(), c.twin.human.c_str(), o.lcm.c_str(),
              dds_note.c_str(), t.robot_tracker.c_str(),
              t.human_tracker.c_str(), c.twin.tracker_hz);
  std::fflush(stdout);
  StopOnSignal stop;
  std::atomic<bool>& stop_flag = stop.flag();
  tw.run(stop_flag, o.duration);
  bus.stop_receive_thread();
  auto s = tw.stats();
  std::printf("s2c twin: %.2f s simulated; %lld robot states, %lld tracker poses, %lld dropped; "
              "%lld commands (%lld refused), %lld human inputs, %lld placements\n",
              s.sim_time, (long long)s.robot_states, (long long)s.tracker_poses, (long long)s.dropped,
              (long long)s.commands, (long long)s.commands_refused, (long long)s.human_inputs,
              (long long)s.resets);
}

}  // namespace

void add_twin_command(CLI::App& app) {
  static TwinOptions o;
  auto* cmd = app.add_subcommand(
      "twin", "Simulated robot, trackers and human speaking the hardware messages over LCM");
  add_config_options(cmd, o.cfg, "twin, console (robot, tracker ids), game and sim settings");
  cmd->add_option("--lcm", o.lcm,
                  "LCM URL (udpm://239.255.76.67:7667?ttl=0; development machines: only inside lcm-netns)")
      ->required();
  cmd->add_flag("--dds", o.dds, "go2: serve rt/lowstate and consume rt/lowcmd like the robot (for go2-bridge)");
  cmd->add_flag("--sport", o.sport,
                "with --dds: serve the Go2's sport mode (rt/api/sport/request|response, "
                "rt/sportmodestate) for `go2-bridge --mode sport`; planar body (console.robot=planar)");
  cmd->add_option("--iface", o.iface, "--dds: network interface (lo on development machines)")->capture_default_str();
  cmd->add_option("--domain", o.domain, "--dds: DDS domain id")->capture_default_str();
  cmd->add_option("--duration", o.duration, "simulated seconds to run (0: until Ctrl-C)")->capture_default_str();
  cmd->callback([] { run_twin(o); });
}

}  // namespace s2c::app
