// The drawing code shared by the window, headless frames and videos: the
// field in 3D with MuJoCo's renderer, the robot tinted by the filter's mode,
// both players' trails with intervention markers, a top-down inset, and 2D
// overlays (scoreboard, Q^ and V gauges, link health and loop timing, job
// progress, a phase banner) and live plots with MuJoCo's figure API.
//
//   HeadlessGl gl;                                   // or a GLFW window's context
//   FieldScene scene(rules, sim, cfg);
//   Renderer r(scene, cfg, 640, 480);
//   r.draw(live, {0, 0, 640, 480}, info);            // into MuJoCo's offscreen buffer
//   r.read_rgb({0, 0, 640, 480}, pixels);
//
// Needs a current OpenGL context for its whole life.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ui/config.h"
#include "ui/live_state.h"
#include "ui/scene.h"

namespace s2c::ui {

enum class View { main = 0, inset = 1 };

// What the frame shows besides the state.
struct FrameInfo {
  int64_t now_us = 0;          // time base of link staleness (steady clock live, log time replayed)
  std::string source;          // e.g. the LCM URL or the log file, shown while waiting
  std::string caption;         // extra line under the scoreboard (e.g. "replay 12.3 s")
  bool recording = false;      // a red REC mark
  // Joint angles per player that override TRIAL_STATE's (replayed
  // trajectories of two jointed robots); empty: TRIAL_STATE / standing pose.
  std::array<std::vector<float>, 2> joints;
};

// Pixel position with the origin at the top-left of the frame.
struct Pixel {
  double col = 0, row = 0;
};

class Renderer {
 public:
  // `width` x `height`: the largest frame drawn offscreen (MuJoCo's buffer)
  // or the window's field area; the font size follows it.
  Renderer(FieldScene& scene, const UiConfig& cfg, int width, int height);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draw into MuJoCo's offscreen buffer (default) or the window's back buffer.
  void use_window(bool window);
  // Live frames (the window, `s2c ui --headless`) rather than offline videos:
  // with quality.shadows = auto, shadows are off on software OpenGL.
  void set_realtime(bool realtime) { realtime_ = realtime; }
  bool shadows() const;
  bool software_gl() const { return software_gl_; }

  // The full frame for `live` in `vp` (GL pixels, origin bottom-left) of the
  // current buffer. Builds the world first when the console switched game,
  // robot model or role.
  void draw(const LiveState& live, mjrRect vp, const FrameInfo& info);
  // MuJoCo's plain mjr_render of the same scene, no overlays or inset (the
  // benchmark's reference).
  void draw_plain(mjrRect vp);

  // RGB, rows bottom-up as OpenGL returns them.
  void read_rgb(mjrRect vp, std::vector<unsigned char>& rgb);

  // Where a world point appeared in the last frame's view, in frame pixels
  // (top-left origin, `frame_height` = the buffer height the frame filled);
  // nullopt when behind the camera or that view was not drawn.
  std::optional<Pixel> project(View view, const double xyz[3], int frame_height) const;
  // The rectangle a view was last drawn into (GL pixels, origin bottom-left).
  mjrRect view_rect(View view) const { return rects_[int(view)]; }

  FieldScene& scene() { return scene_; }
  const mjrContext& context() const { return con_; }
  mjvScene& mjv_scene() { return scn_; }
  const mjvOption& options() const { return opt_; }
  // The spec shown when no TRIAL_STATE has arrived (from the config).
  void set_default_spec(const SceneSpec& s) { default_spec_ = s; }
  const SceneSpec& default_spec() const { return default_spec_; }
  // A spec that wins over TRIAL_STATE's game, robot model and role (replays
  // of simulated games, where both players may be robots).
  void set_fixed_spec(std::optional<SceneSpec> s) { fixed_spec_ = std::move(s); }
  // Turns overlays on or off between frames (e.g. the window's inset toggle).
  OverlayConfig& overlays() { return cfg_.overlays; }

 private:
  void rebuild_gl();
  void set_cameras();
  void tint_robot(const LiveState& live);
  void render_views(const LiveState& live, mjrRect vp);
  void draw_trails_gl(const LiveState& live, View view);
  void draw_overlays(const LiveState& live, mjrRect vp, const FrameInfo& info);
  void draw_gauges(const LiveState& live, mjrRect area);
  void draw_plots(const LiveState& live, mjrRect area);
  void draw_banner(const LiveState& live, mjrRect vp, const FrameInfo& info);
  void set_flags(bool inset);

  FieldScene& scene_;
  UiConfig cfg_;
  int width_, height_, font_scale_;
  SceneSpec default_spec_;
  std::optional<SceneSpec> fixed_spec_;
  const mjModel* gl_model_ = nullptr;  // the model the GL resources were made for
  bool window_ = false;
  bool realtime_ = false;
  bool software_gl_ = false;
  mjvScene scn_;
  mjvOption opt_;
  mjrContext con_;
  mjvCamera cam_[2];
  mjvGLCamera glcam_[2];
  mjrRect rects_[2] = {{0, 0, 0, 0}, {0, 0, 0, 0}};
  bool drawn_[2] = {false, false};
  std::vector<std::unique_ptr<mjvFigure>> figs_;
};

// Frame layout helpers (exposed for the window's panel placement and tests).
mjrRect inset_rect(mjrRect vp, const game::Rules& rules);

}  // namespace s2c::ui
