// `s2c go2-bridge`: the Unitree Go2 driver. Low-level mode (the default):
// streams rt/lowcmd at 500 Hz from the console's 50 Hz ROBOT_CMD and publishes
// ROBOT_STATE from rt/lowstate, with the driver's own watchdogs and limits.
// Sport mode (--mode sport): the console's velocity commands through the
// robot's own locomotion service (Move/StopMove/Damp/StandUp... on
// rt/api/sport/request), state from rt/sportmodestate (hardware/go2/sport_*).
// docs/HARDWARE.md says how to connect the robot and which mode to use.
#include <cstdio>
#include <stdexcept>

#include "app/commands.h"
#include "app/stop_signal.h"
#include "app/config.h"
#include "backend/comm/bus.h"
#include "hardware/go2/bridge.h"
#include "hardware/go2/limits.h"
#include "hardware/go2/sport_bridge.h"

namespace s2c::app {
namespace {

struct BridgeOptions {
  ConfigOptions cfg;
  std::string iface, lcm;
  std::string mode = "lowlevel";
  int domain = 0;
  bool dry_run = false;
  double duration = 0;
};

void run_sport(const BridgeOptions& o, const Config& c) {
  comm::Bus bus(o.lcm);
  go2::Go2BridgeOptions bo;
  bo.dds = {o.iface, o.domain};
  bo.dry_run = o.dry_run;
  bo.duration_s = o.duration;
  go2::SportBridge bridge(bo, c.go2_bridge, bus);

  StopOnSignal stop;
  std::atomic<bool>& stop_flag = stop.flag();
  std::printf("s2c go2-bridge: sport mode, DDS domain %d on %s, LCM %s%s; waiting up to %.1f s for "
              "rt/sportmodestate\n",
              o.domain, o.iface.c_str(), o.lcm.c_str(), o.dry_run ? " (dry run)" : "",
              c.go2_bridge.startup_wait_s);
  std::fflush(stdout);
  if (!bridge.wait_for_state(stop_flag)) {
    if (stop_flag.load()) throw std::runtime_error("interrupted before the first rt/sportmodestate");
    char msg[256];
    std::snprintf(msg, sizeof msg,
                  "no rt/sportmodestate on %s (domain %d) within %.1f s: refusing to start (robot on, "
                  "sport service running, right interface?)",
                  o.iface.c_str(), o.domain, c.go2_bridge.startup_wait_s);
    throw std::runtime_error(msg);
  }
  std::printf("s2c go2-bridge: rt/sportmodestate arrived; calling the sport service at the console's "
              "rate (nothing sent until ROBOT_CMD asks)\n");
  std::fflush(stdout);
  bridge.run(stop_flag, stdout);

  const go2::SportBridgeReport r = bridge.report();
  const auto& s = r.core;
  std::printf(
      "s2c go2-bridge: %lld sport calls %s (%lld Move), %lld replies (%lld errors); %lld "
      "rt/sportmodestate in, %lld ROBOT_STATE out; ROBOT_CMD %lld accepted, %lld refused (invalid "
      "%lld, joint command %lld, not standing %lld, stale state %lld, out of order %lld, stale or "
      "future utime %lld); watchdog trips: ROBOT_CMD %lld, rt/sportmodestate %lld; stale-command "
      "stops %lld; clamped %lld; overruns %lld; final mode %s (%s)\n",
      (long long)(o.dry_run ? r.calls_printed : r.calls_sent), o.dry_run ? "printed (not sent)" : "sent",
      (long long)s.moves, (long long)r.replies, (long long)r.reply_errors, (long long)r.states_received,
      (long long)r.states_published, (long long)s.commands_accepted, (long long)s.refused(),
      (long long)s.refused_invalid, (long long)s.refused_wrong_mode, (long long)s.refused_not_standing,
      (long long)s.refused_no_state, (long long)s.refused_out_of_order, (long long)s.refused_stale,
      (long long)s.cmd_timeouts, (long long)s.state_timeouts, (long long)s.stale_stops,
      (long long)s.clamped, (long long)r.overruns, go2::sport_mode_name(r.mode),
      go2::sport_cause_name(r.cause));
  if (r.write_failures > 0) {
    std::fprintf(stderr, "s2c go2-bridge: %lld sport requests failed to write\n",
                 (long long)r.write_failures);
    set_exit_code(1);
  }
}

void run_bridge(const BridgeOptions& o) {
  Config c;
  load_config(o.cfg, c);
  const std::string where = o.cfg.file.empty() ? "config" : o.cfg.file;
  c.go2_bridge.validate(where);
  if (o.duration < 0)
    throw_input("--duration", "duration", std::to_string(o.duration), "expected >= 0 seconds");
  if (o.mode == "sport") {
    run_sport(o, c);
    return;
  }
  const go2::Go2Limits limits = go2::go2_model_limits(c.sim, c.game);
  comm::Bus bus(o.lcm);
  go2::Go2BridgeOptions bo;
  bo.dds = {o.iface, o.domain};
  bo.dry_run = o.dry_run;
  bo.duration_s = o.duration;
  go2::Go2Bridge bridge(bo, c.go2_bridge, limits, bus);

  StopOnSignal stop;
  std::atomic<bool>& stop_flag = stop.flag();
  std::printf("s2c go2-bridge: DDS domain %d on %s, LCM %s%s; waiting up to %.1f s for rt/lowstate\n",
              o.domain, o.iface.c_str(), o.lcm.c_str(), o.dry_run ? " (dry run)" : "",
              c.go2_bridge.startup_wait_s);
  std::fflush(stdout);
  if (!bridge.wait_for_state(stop_flag)) {
    if (stop_flag.load()) throw std::runtime_error("interrupted before the first rt/lowstate");
    char msg[256];
    std::snprintf(msg, sizeof msg,
                  "no rt/lowstate on %s (domain %d) within %.1f s: refusing to start (robot on, "
                  "sport mode released, right interface?)",
                  o.iface.c_str(), o.domain, c.go2_bridge.startup_wait_s);
    throw std::runtime_error(msg);
  }
  std::printf("s2c go2-bridge: rt/lowstate arrived; streaming rt/lowcmd at %.0f Hz (damping until "
              "ROBOT_CMD asks otherwise)\n",
              c.go2_bridge.command_hz);
  std::fflush(stdout);
  bridge.run(stop_flag, stdout);

  const go2::BridgeReport r = bridge.report();
  const auto& s = r.core;
  std::printf(
      "s2c go2-bridge: %lld frames %s, %lld rt/lowstate in, %lld ROBOT_STATE out; ROBOT_CMD %lld "
      "accepted, %lld refused (invalid %lld, not standing %lld, stopped %lld, stale state %lld, "
      "out of order %lld, stale or future utime %lld); rt/lowstate dropped %lld (header %lld, "
      "CRC %lld, non-finite %lld); "
      "watchdog trips: ROBOT_CMD %lld, rt/lowstate %lld; clamped frames %lld; overruns %lld; "
      "final mode %s (%s)\n",
      (long long)(o.dry_run ? r.frames_printed : r.frames_sent),
      o.dry_run ? "printed (not sent)" : "sent", (long long)r.states_received,
      (long long)r.states_published, (long long)s.commands_accepted, (long long)s.refused(),
      (long long)s.refused_invalid, (long long)s.refused_not_standing,
      (long long)s.refused_stopped, (long long)s.refused_no_state, (long long)s.refused_out_of_order,
      (long long)s.refused_stale, (long long)s.lowstate_dropped(), (long long)s.lowstate_bad_header,
      (long long)s.lowstate_bad_crc, (long long)s.lowstate_nonfinite, (long long)s.cmd_timeouts,
      (long long)s.state_timeouts, (long long)s.clamped_q, (long long)r.overruns,
      go2::mode_name(r.mode), go2::cause_name(r.cause));
  if (r.write_failures > 0) {
    std::fprintf(stderr, "s2c go2-bridge: %lld rt/lowcmd writes failed\n",
                 (long long)r.write_failures);
    set_exit_code(1);
  }
}

}  // namespace

void add_go2_bridge_command(CLI::App& app) {
  static BridgeOptions o;
  auto* cmd = app.add_subcommand(
      "go2-bridge",
      "Unitree Go2 driver: low-level (ROBOT_CMD -> rt/lowcmd at 500 Hz, rt/lowstate -> ROBOT_STATE, "
      "its own watchdogs, limits, stand/sit) or sport mode (velocity ROBOT_CMD -> the robot's sport "
      "service, rt/sportmodestate -> ROBOT_STATE)");
  add_config_options(cmd, o.cfg, "go2_bridge (and sim.robots.go2) settings");
  cmd->add_option("--iface", o.iface, "the only network interface DDS may use (the robot's: "
                                      "e.g. eth0 on 192.168.123.0/24)")
      ->required();
  cmd->add_option("--mode", o.mode,
                  "lowlevel: joint targets from the console (go2 policies); sport: velocity "
                  "commands (planar policies, console.robot=planar) through Unitree's sport service")
      ->check(CLI::IsMember({"lowlevel", "sport"}))
      ->capture_default_str();
  cmd->add_option("--domain", o.domain, "DDS domain id (the Go2 uses 0)")->capture_default_str();
  cmd->add_option("--lcm", o.lcm, "LCM URL of the console's bus (udpm://...)")->required();
  cmd->add_flag("--dry-run", o.dry_run,
                "print the rt/lowcmd frames (sport: the calls) it would send; never publish them");
  cmd->add_option("--duration", o.duration, "stop after this many seconds (0: until Ctrl-C)")
      ->capture_default_str();
  cmd->callback([] { run_bridge(o); });
}

}  // namespace s2c::app
