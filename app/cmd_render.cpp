// `s2c render`: a recorded round (LCM log) or a simulated game (trajectory
// CSV from `s2c sim --record`) to MP4 with the operator UI's overlays
// (ui/replay.h).
#include <cstdio>

#include "app/commands.h"
#include "app/config.h"
#include "backend/base/error.h"
#include "backend/base/progress.h"
#include "ui/config.h"
#include "ui/replay.h"

namespace s2c::app {
namespace {

struct RenderCmdOptions {
  ConfigOptions cfg;
  std::string log, trajectory, out, game, robot, opponent, method;
  std::vector<std::string> skins;
  int width = 1280, height = 720, episode = -1;
  double fps = 0;
};

void run(const RenderCmdOptions& o) {
  if (o.log.empty() == o.trajectory.empty())
    throw InputError("s2c render: give exactly one of --log ROUND.lcmlog or --trajectory GAME.csv");
  if (o.width < 64 || o.width > 4096 || o.width % 2)
    throw_input("--width", "width", std::to_string(o.width), "expected an even number in 64..4096");
  if (o.height < 64 || o.height > 4096 || o.height % 2)
    throw_input("--height", "height", std::to_string(o.height), "expected an even number in 64..4096");
  if (o.fps < 0 || o.fps > 120) throw_input("--fps", "fps", std::to_string(o.fps), "expected 1..120 (0: ui.fps)");
  std::vector<std::string> flags;
  if (!o.game.empty()) flags.push_back("game.variant=" + o.game);
  if (!o.robot.empty()) flags.push_back("sim.player0=" + o.robot);
  if (!o.opponent.empty()) flags.push_back("sim.player1=" + o.opponent);
  Config c;
  load_config(o.cfg, c, flags);

  ui::RenderOptions r;
  r.rules = c.game;
  r.sim = c.sim;
  r.ui = c.ui;
  for (const auto& s : o.skins) r.ui.skins.push_back(ui::parse_skin_flag(s));
  r.width = o.width;
  r.height = o.height;
  r.fps = o.fps;
  r.episode = o.episode;
  r.method = o.method;
  std::unique_ptr<Progress> bar;
  r.progress = [&](int done, int total) {
    if (!bar) bar = std::make_unique<Progress>("render", total, "frames", 5.0);
    bar->update(done);
  };
  ui::RenderResult res = o.log.empty() ? ui::render_trajectory_video(o.trajectory, o.out, r)
                                       : ui::render_log_video(o.log, o.out, r);
  if (bar) bar->finish();
  std::printf("s2c render: %d frames (%.2f s at %g fps, %s) -> %s\n", res.frames, res.duration_s,
              o.fps > 0 ? o.fps : r.ui.fps, res.codec.c_str(), res.out.c_str());
}

}  // namespace

void add_render_command(CLI::App& app) {
  static RenderCmdOptions o;
  auto* cmd = app.add_subcommand(
      "render", "Render a recorded round (LCM log) or a simulated game (trajectory CSV) to MP4");
  add_config_options(cmd, o.cfg, "game, sim and ui settings");
  cmd->add_option("--log", o.log, "LCM log of a round (the console's per-round log)");
  cmd->add_option("--trajectory", o.trajectory, "trajectory CSV written by `s2c sim --record`");
  cmd->add_option("--out", o.out, "output video (.mp4)")->required();
  cmd->add_option("--episode", o.episode, "trajectory: episode to render (default: the first)");
  cmd->add_option("--game", o.game, "trajectory without a game column: symmetric | asymmetric")
      ->check(CLI::IsMember({"symmetric", "asymmetric"}));
  cmd->add_option("--robot", o.robot, "trajectory without model columns: player 0's robot");
  cmd->add_option("--opponent", o.opponent, "trajectory without model columns: player 1's model");
  cmd->add_option("--method", o.method, "method name shown on the scoreboard (trajectories)");
  cmd->add_option("--width", o.width, "video width")->capture_default_str();
  cmd->add_option("--height", o.height, "video height")->capture_default_str();
  cmd->add_option("--fps", o.fps, "frame rate (default: ui.fps)");
  cmd->add_option("--skin", o.skins, "mesh skin, as for `s2c ui --skin` (repeatable)");
  cmd->callback([] { run(o); });
}

}  // namespace s2c::app
