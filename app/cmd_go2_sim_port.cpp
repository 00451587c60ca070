// `s2c go2-sim-port`: a simulated Go2 behind the robot's own DDS interface
// (rt/lowstate out, rt/lowcmd in with the firmware's CRC check), so that
// `s2c go2-bridge` can be run and tested without hardware. On development
// machines run it only inside tests/tools/lcm-netns with --iface lo.
#include <cstdio>

#include "app/commands.h"
#include "app/stop_signal.h"
#include "app/config.h"
#include "hardware/go2/sim_port.h"

namespace s2c::app {
namespace {

struct SimPortOptions {
  ConfigOptions cfg;
  std::string iface = "lo";
  int domain = 0;
  double duration = 0;
};

void run_sim_port(const SimPortOptions& o) {
  Config c;
  load_config(o.cfg, c);
  if (o.duration < 0)
    throw_input("--duration", "duration", std::to_string(o.duration), "expected >= 0 seconds");
  go2::Go2SimPort port({o.iface, o.domain}, c.go2_bridge.sim_port, c.sim, c.game);
  StopOnSignal stop;
  std::atomic<bool>& stop_flag = stop.flag();
  std::printf("s2c go2-sim-port: simulated Go2 on DDS domain %d, %s; physics %.4f s; serving "
              "rt/lowstate, checking rt/lowcmd CRCs\n",
              o.domain, o.iface.c_str(), c.go2_bridge.sim_port.physics_dt);
  std::fflush(stdout);
  port.run(stop_flag, o.duration);
  const go2::PortStats s = port.stats();
  std::printf("s2c go2-sim-port: %.2f s simulated; rt/lowcmd %lld received, %lld accepted, %lld "
              "dropped for a wrong CRC; %lld rt/lowstate published; trunk height %.3f m\n",
              port.time(), (long long)s.frames_received, (long long)s.frames_accepted,
              (long long)s.rejected_crc, (long long)s.states_published, port.trunk_height());
}

}  // namespace

void add_go2_sim_port_command(CLI::App& app) {
  static SimPortOptions o;
  auto* cmd = app.add_subcommand(
      "go2-sim-port",
      "Simulated Go2 speaking the robot's DDS interface (rt/lowstate, rt/lowcmd with CRC check) "
      "for go2-bridge without hardware");
  add_config_options(cmd, o.cfg, "go2_bridge.sim_port and sim settings");
  cmd->add_option("--iface", o.iface, "network interface for DDS (lo on development machines, "
                                      "inside lcm-netns)")
      ->capture_default_str();
  cmd->add_option("--domain", o.domain, "DDS domain id")->capture_default_str();
  cmd->add_option("--duration", o.duration, "simulated seconds to serve (0: until Ctrl-C)")
      ->capture_default_str();
  cmd->callback([] { run_sim_port(o); });
}

}  // namespace s2c::app
