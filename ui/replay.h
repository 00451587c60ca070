// Offline videos with the live overlays: a recorded round's LCM log
// (TRIAL_STATE, CONSOLE_STATUS and ROUND_EVENT replayed with frame timing
// from the messages' utimes) or a simulated game's trajectory CSV (written by
// `s2c sim --record`, and by the experiment pipeline for tournament games).
// Headless (EGL); one call renders one file.
//
//   RenderOptions o;  o.rules = cfg.game;  o.sim = cfg.sim;  o.ui = ui_cfg;
//   auto r = render_trajectory_video("runs/X/games/g17.csv", "runs/X/videos/g17.mp4", o);
//   std::printf("%d frames, %.1f s\n", r.frames, r.duration_s);
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "backend/comm/messages.h"
#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "ui/config.h"
#include "ui/scene.h"

namespace s2c::ui {

struct RenderOptions {
  game::Rules rules;        // field geometry (the variant may come from the data)
  sim::SimConfig sim;       // robot parameters; player0/player1 name the models of a CSV
  UiConfig ui;              // overlays, camera, quality, skins, fps
  int width = 1280, height = 720;
  double fps = 0;           // 0: ui.fps
  // Trajectory CSVs: which episode (the `episode` column); -1: the first one.
  int episode = -1;
  std::string method;       // shown as the robot's method (trajectories)
  std::string caption;      // extra scoreboard line; empty: the source file name
  // Called after every frame with (frames done, frames in all); may be empty.
  std::function<void(int, int)> progress;
};

struct RenderResult {
  int frames = 0;
  double duration_s = 0;    // frames / fps
  std::string codec;        // the MP4 codec used (avc1 or mp4v)
  std::string out;
};

// Replays TRIAL_STATE (plus CONSOLE_STATUS and ROUND_EVENT when present)
// from an LCM log. Frames at ui.fps from the first to the last TRIAL_STATE
// utime: floor(span * fps) + 1 frames. InputError naming the file when it is
// missing, not an LCM log, or holds no TRIAL_STATE.
RenderResult render_log_video(const std::string& log_path, const std::string& out_mp4,
                              const RenderOptions& options);

// One simulated game from a trajectory CSV. Frames at fps over the episode's
// `t` column: floor(t_last * fps) + 1 frames. Player 0 is drawn as "the
// robot" (tinted by the optional p0_filter_mode column), player 1 as its
// opponent. Game variant and player models: the CSV's game / p0_model /
// p1_model columns when present, else options.rules.variant and
// options.sim.player0/1. InputError naming the file, column or episode.
RenderResult render_trajectory_video(const std::string& csv_path, const std::string& out_mp4,
                                     const RenderOptions& options);

// A trajectory CSV episode as TRIAL_STATE messages (one per row; the final
// row, which carries the outcome, becomes PHASE_FINISHED) plus per-row joint
// angles of both players. Exposed for tests and other front ends.
struct Trajectory {
  SceneSpec spec;
  std::vector<s2c_lcm::trial_state_t> states;
  std::vector<std::array<std::vector<float>, 2>> joints;
  std::string outcome;      // the `event` of the last row ("" when the game did not end)
  bool has_filter = false;  // p0_filter_mode column present
};
Trajectory load_trajectory(const std::string& csv_path, const RenderOptions& options);

}  // namespace s2c::ui
