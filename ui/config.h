// Settings of the operator UI and the video renderer (config section `ui`):
// cameras, render quality, which overlays are drawn, colours of the filter
// modes, trail and plot lengths, the twin's human drive, and visual skins.
// Every key has a default here; `s2c ui`, `s2c render` and `s2c bench render`
// read it from the same YAML file as the game and sim sections.
#pragma once

#include <string>
#include <vector>

#include "backend/base/config.h"

namespace s2c::ui {

// A mesh file (any format assimp reads) that replaces primitive visuals
// (given as --skin flags; see parse_skin_flag).
struct SkinSpec {
  std::string target = "robot";  // robot | human | venue | player0 | player1
  std::string file;              // .obj .dae .gltf .glb .fbx .stl .ply ...
  std::vector<double> scale{1, 1, 1};      // per-axis scale applied to the vertices
  std::vector<double> offset{0, 0, 0};     // position in the target body's frame (m)
  std::vector<double> rotation{0, 0, 0};   // XYZ Euler angles (degrees), mesh to body
  std::vector<double> rgba{};              // empty: the file's first material colour
  bool hide_primitives = true;             // hide the target body's own primitive geoms
};

struct CameraConfig {
  double azimuth = 90;      // degrees; 90 looks along +y (x runs left to right)
  double elevation = -48;   // degrees
  double distance = 0;      // m; 0: fit the field
  std::vector<double> lookat{};  // [x, y, z]; empty: field centre
  void visit(config::Visitor& v) {
    v.value("azimuth", azimuth, -360, 360, "main camera azimuth (deg; 90 = x left to right)");
    v.value("elevation", elevation, -90, 0, "main camera elevation (deg)");
    v.value("distance", distance, 0, 100, "main camera distance (m; 0 = fit the field)");
    v.value("lookat", lookat, -100, 100, "main camera target [x, y, z] (empty = field centre)");
  }
};

struct QualityConfig {
  // auto: on, except for live frames on software OpenGL (llvmpipe), where
  // shadow mapping costs more than everything else together.
  std::string shadows = "auto";
  int shadow_size = 1024;   // shadow map texels
  bool reflection = false;  // floor reflection (renders the scene twice)
  bool skybox = false;      // the default camera never sees the sky
  int msaa = 0;             // offscreen multisamples (0: none)
  void visit(config::Visitor& v) {
    v.value("shadows", shadows, {"auto", "on", "off"},
            "shadow mapping: on, off, or auto (off for live frames on software OpenGL)");
    v.value("shadow_size", shadow_size, 64, 8192, "shadow map size (texels)");
    v.value("reflection", reflection, "floor reflection (renders the scene twice)");
    v.value("skybox", skybox, "draw the sky box");
    v.value("msaa", msaa, 0, 16, "multisamples of the offscreen buffer (0: none)");
  }
};

struct OverlayConfig {
  bool trails = true;        // both players' paths
  bool markers = true;       // trail markers where the filter intervened
  bool tint = true;          // robot coloured by the filter's mode
  bool gauges = true;        // Q^ and V bars
  bool scoreboard = true;    // round, role, method, clock, session rates
  bool health = true;        // link health, loop timing, jobs
  bool plots = true;         // live figures: Q^/V, margins, human speed
  bool inset = true;         // top-down view
  bool banner = true;        // countdown / result / e-stop banner
  void visit(config::Visitor& v) {
    v.value("trails", trails, "draw both players' trails");
    v.value("markers", markers, "mark trail points where the filter intervened");
    v.value("tint", tint, "tint the robot by the filter's mode");
    v.value("gauges", gauges, "Q^ and V gauges");
    v.value("scoreboard", scoreboard, "scoreboard: round, role, method, clock, session rates");
    v.value("health", health, "link health, loop timing and job progress");
    v.value("plots", plots, "live plots: Q^ and V, margins, human speed");
    v.value("inset", inset, "top-down inset view");
    v.value("banner", banner, "countdown, result and e-stop banner");
  }
};

struct ModeColors {
  std::vector<double> pass{0.2, 0.45, 0.95, 1};       // filter passed the task action
  std::vector<double> projected{1.0, 0.85, 0.1, 1};   // action projected (Q-CBF)
  std::vector<double> fallback{1.0, 0.12, 0.1, 1};    // fallback policy in control
  void visit(config::Visitor& v) {
    v.value("pass", pass, 0, 1, "robot colour when the filter passes the action [r,g,b,a]");
    v.value("projected", projected, 0, 1, "robot colour when the action is projected");
    v.value("fallback", fallback, 0, 1, "robot colour when the fallback is in control");
  }
};

struct DriveConfig {
  double speed = 1.5;          // m/s with the arrow keys / full stick
  double sprint = 3.0;         // m/s with shift held
  double rate_hz = 25;         // HUMAN_INPUT messages per second while driving
  double deadzone = 0.15;      // gamepad stick dead zone
  void visit(config::Visitor& v) {
    v.value("speed", speed, 0, 10, "human speed with arrow keys or full stick (m/s)");
    v.value("sprint", sprint, 0, 10, "human speed with shift held (m/s)");
    v.value("rate_hz", rate_hz, 1, 200, "HUMAN_INPUT rate while driving (Hz)");
    v.value("deadzone", deadzone, 0, 0.9, "gamepad stick dead zone");
  }
};

struct UiConfig {
  CameraConfig camera;
  QualityConfig quality;
  OverlayConfig overlays;
  ModeColors colors;
  DriveConfig drive;
  double trail_s = 10;   // trail length (s)
  double plot_s = 8;     // plot window (s)
  double fps = 25;       // video frame rate and headless render rate
  std::vector<SkinSpec> skins;  // set from --skin flags (YAML lists of maps are not config keys)
  void visit(config::Visitor& v) {
    config::section(v, "camera", camera, "main camera");
    config::section(v, "quality", quality, "render quality");
    config::section(v, "overlays", overlays, "what is drawn over the field");
    config::section(v, "colors", colors, "robot tint per filter mode");
    config::section(v, "drive", drive, "keyboard / gamepad drive of the twin's human");
    v.value("trail_s", trail_s, 0.1, 600, "trail length (s)");
    v.value("plot_s", plot_s, 0.5, 60, "live plot window (s)");
    v.value("fps", fps, 1, 120, "video frame rate and headless render rate (frames/s)");
  }
};

// The application's sections plus `ui`, for programs whose config schema has
// no `ui` section of its own (app::Config has one; `s2c ui` uses that).
template <class AppConfig>
struct WithUi {
  AppConfig app;
  UiConfig ui;
  void visit(config::Visitor& v) {
    app.visit(v);
    config::section(v, "ui", ui, "operator UI and videos: camera, quality, overlays, colours");
  }
};

// Parses one --skin flag: "FILE" or "target=robot,file=FILE,scale=0.01,
// offset=0:0:0.1,rotation=90:0:0,rgba=1:1:1:1,hide=0". Throws InputError
// naming the flag and the bad part.
SkinSpec parse_skin_flag(const std::string& text);

}  // namespace s2c::ui
