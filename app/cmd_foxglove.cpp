// `s2c foxglove`: the LCM bus in Foxglove, live (backend/foxglove/server.h):
// a Foxglove WebSocket server (subprotocol foxglove.websocket.v1) advertising
// every s2c channel it sees as JSON, plus /s2c/scene (the field and both
// players) and /s2c/filter (Q^, V, threshold for the Plot panel) derived from
// TRIAL_STATE. Field geometry, footprints and mode colours come from the same
// config the console and the UI read (sections game, sim, ui).
#include <algorithm>
#include <cstdio>
#include <string>

#include "app/commands.h"
#include "app/config.h"
#include "app/serve_bus.h"
#include "backend/base/error.h"
#include "backend/comm/bus.h"
#include "backend/foxglove/server.h"
#include "backend/sim/robots/registry.h"

namespace s2c::app {
namespace {

// The console's bus as the packaged systemd unit starts it (as `s2c lcm`).
constexpr const char* kDefaultUrl = "udpm://239.255.76.67:7667?ttl=1";

struct FoxgloveCmdOptions {
  ConfigOptions cfg;
  std::string url = kDefaultUrl;
  std::string listen = "127.0.0.1";
  int64_t port = 8765;
  int64_t queue_bytes = int64_t(4) << 20;
  double seconds = 0;    // 0: until Ctrl-C
  double status_s = 10;  // seconds between status lines (0: none)
};

foxglove::Rgba rgba_of(const std::vector<double>& v, const foxglove::Rgba& dflt) {
  foxglove::Rgba c = dflt;
  for (size_t i = 0; i < std::min<size_t>(4, v.size()); ++i) c[i] = v[i];
  return c;
}

void run(const FoxgloveCmdOptions& o) {
  if (o.url.rfind("file://", 0) == 0)
    throw_input("--lcm", "url", o.url, "a live bus (memq://, udpm://...), not a log");
  if (o.seconds < 0) throw_input("--seconds", "seconds", std::to_string(o.seconds), "expected >= 0");
  if (o.status_s < 0) throw_input("--status", "seconds", std::to_string(o.status_s), "expected >= 0");
  Config c;
  load_config(o.cfg, c);
  foxglove::ServerOptions s;
  s.listen = o.listen;
  s.port = o.port;
  s.queue_bytes = o.queue_bytes;
  s.scene.rules = c.game;
  for (const auto& name : sim::robot_names()) s.scene.hulls[name] = sim::make_robot_model(name, c.sim.robots)->hull();
  s.scene.mode_rgba = {rgba_of(c.ui.colors.pass, s.scene.mode_rgba[0]),
                       rgba_of(c.ui.colors.projected, s.scene.mode_rgba[1]),
                       rgba_of(c.ui.colors.fallback, s.scene.mode_rgba[2])};
  comm::Bus bus(o.url);
  foxglove::Server server(bus, s);
  std::printf("s2c foxglove: listening on ws://%s (Foxglove: Open connection, Foxglove WebSocket), bus %s, "
              "queue %lld bytes per client\n",
              server.address().c_str(), o.url.c_str(), (long long)o.queue_bytes);
  std::fflush(stdout);
  auto line = [&](const char* what) {
    const auto st = server.stats();
    std::printf("s2c foxglove: %s: %lld client(s), %lld accepted, %lld dropped slow, %lld channels, "
                "%lld bus messages, %lld undecoded, %lld backlog dropped, %lld sent, %lld bad requests\n",
                what, (long long)st.clients, (long long)st.accepted, (long long)st.dropped_slow,
                (long long)st.channels, (long long)st.bus_messages, (long long)st.undecoded,
                (long long)st.backlog_dropped, (long long)st.sent, (long long)st.bad_requests);
    std::fflush(stdout);
  };
  serve_bus(bus, o.seconds, o.status_s, line);
  server.stop();
  line("stopped");
}

}  // namespace

void add_foxglove_command(CLI::App& app) {
  static FoxgloveCmdOptions o;
  auto* cmd = app.add_subcommand("foxglove", "Serve the LCM bus to Foxglove (WebSocket): every channel as JSON, "
                                             "the field scene and the filter's traces");
  cmd->add_option("--port", o.port, "TCP port to listen on (0 picks a free one)")->capture_default_str();
  cmd->add_option("--listen", o.listen, "IPv4 address to listen on, or localhost")->capture_default_str();
  cmd->add_option("--lcm,--url", o.url, "the bus: udpm://GROUP:PORT?ttl=N or memq://")->capture_default_str();
  cmd->add_option("--queue-bytes", o.queue_bytes, "bytes waiting per client before it is dropped as too slow")
      ->capture_default_str();
  cmd->add_option("--seconds", o.seconds, "stop after this many seconds (default: Ctrl-C)");
  cmd->add_option("--status", o.status_s, "seconds between status lines (0: none)")->capture_default_str();
  add_config_options(cmd, o.cfg, "game (field), sim (footprints) and ui (mode colours) settings");
  cmd->footer(
      "In Foxglove: Open connection > Foxglove WebSocket > ws://localhost:8765. Channels: each s2c LCM channel\n"
      "seen on the bus (TRIAL_STATE, ROUND_EVENT, ROBOT_STATE, ...; JSON as `s2c lcm echo` prints it, schema\n"
      "the LCM type), /s2c/scene (foxglove.SceneUpdate: field, end zones, both players coloured by the\n"
      "filter's mode, the score) for the 3D panel, and /s2c/filter (q_hat, value, threshold, correction,\n"
      "mode, interventions) for the Plot panel. Clients only read. A client whose queue passes --queue-bytes\n"
      "is dropped; the bus is never slowed. Listens on loopback unless --listen names another address: from\n"
      "another machine, tunnel it (ssh -L 8765:localhost:8765 field-pc). See docs/UI.md. Bad input exits 2.");
  cmd->callback([] { run(o); });
}

}  // namespace s2c::app
