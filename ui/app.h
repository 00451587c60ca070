// `s2c ui`: the operator UI process. Subscribes to the console's messages on
// an LCM URL and draws the field with the overlays, either in a window with
// the ImGui operator panel (GLFW) or headless (EGL), optionally recording an
// MP4 and writing a PNG screenshot; stops after --duration / --frames, on
// SIGINT/SIGTERM, or when the window closes.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "backend/comm/auth.h"
#include "backend/comm/bus.h"
#include "backend/game/rules.h"
#include "backend/sim/config.h"
#include "ui/config.h"

namespace s2c::ui {

struct UiOptions {
  std::string lcm_url;        // shown in the frame; the bus is opened by the caller
  bool headless = false;
  std::string record;         // MP4 path ("" none)
  std::string screenshot;     // PNG path, written at exit (window: also on P)
  int width = 1280, height = 720;
  double duration_s = 0;      // 0: no limit
  int64_t frames = 0;         // 0: no limit
  std::optional<comm::HmacKey> key;
  std::string sender;         // empty: default_sender("ui")
  game::Rules rules;
  sim::SimConfig sim;
  UiConfig ui;
};

struct UiRunResult {
  int64_t frames = 0;            // frames drawn
  int64_t video_frames = 0;      // frames in the recording (real-time pacing repeats late frames)
  int64_t trial_states = 0;      // TRIAL_STATE messages received
  int64_t commands_sent = 0;
};

// Runs until a stop condition. The bus must not have a receive thread (the
// UI drains it between frames). std::runtime_error when no window or EGL
// context can be created.
UiRunResult run_ui(const UiOptions& options, comm::Bus& bus);

}  // namespace s2c::ui
