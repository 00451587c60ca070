// The operator panel (Dear ImGui): choose role and method (from
// CONSOLE_STATUS.methods), arm, start, abort, a prominent e-stop, reset it,
// annotate the last round (text, outcome override), export the trials; the
// keyboard shortcuts for the same actions; and the keyboard / gamepad drive
// of the twin's human (OPERATOR_CMD HUMAN_INPUT with a desired velocity).
//
// Every button and shortcut calls one PanelActions function, which calls the
// OperatorClient; draw_panel only needs an ImGui frame, so tests run it in a
// headless ImGui context and inject clicks and keys through ImGuiIO.
//
// Keys (GLFW key codes, as the GLFW backend of ImGui 1.86 reports them):
//   Space / Esc  e-stop          Shift+R  reset e-stop
//   A  arm       S  start        X  abort
//   N  annotate (focus the note) E  export
//   H  toggle human drive        arrows  drive (Shift: sprint)
//   C  toggle the inset          P  screenshot     Ctrl+Q  quit
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ui/config.h"
#include "ui/live_state.h"
#include "ui/operator.h"

namespace s2c::ui {

struct PanelState {
  int role = 0;       // index into roles_for(game)
  int method = 0;     // index into CONSOLE_STATUS.methods
  char note[512] = {0};
  int outcome = 0;    // index into outcome_choices()
  int format = 0;     // index into export_formats()
  bool drive = false; // keyboard / gamepad drive the twin's human
  std::string message;               // result of the last action, shown in the panel
  bool quit = false, screenshot = false, toggle_inset = false;
  bool focus_note = false;
  // Screen rectangles [x0, y0, x1, y1] of the action buttons in the last
  // frame, by label ("E-STOP", "Arm", "Start", ...): for tests and layout.
  std::map<std::string, std::array<float, 4>> rects;
  // Human drive bookkeeping.
  std::array<float, 2> drive_v{0, 0};
  double drive_last_sent = -1e9;
  bool drive_moving = false;
};

std::vector<std::string> roles_for(const std::string& game);  // attacker/defender or player0/player1
const std::vector<std::string>& outcome_choices();            // "", robot, human, draw, void
const std::vector<std::string>& export_formats();             // csv, json, report

// The actions behind the buttons and shortcuts; each sets state.message.
class PanelActions {
 public:
  PanelActions(PanelState& state, const LiveState& live, OperatorClient& op)
      : s_(state), live_(live), op_(op) {}
  void arm();
  void start();
  void abort();
  void estop();
  void reset_estop();
  void annotate();
  void export_trials();
  // Sends HUMAN_INPUT for the desired velocity v (m/s, world frame) at the
  // drive rate while it is non-zero, and one zero command when it stops.
  void drive(std::array<float, 2> v, double now_s, double rate_hz);

  std::string game() const;
  std::vector<std::string> methods() const;

 private:
  void report(bool ok, const std::string& what);
  PanelState& s_;
  const LiveState& live_;
  OperatorClient& op_;
};

// Draws the panel as a fixed window at (x, y) of size (w, h) in ImGui's
// display coordinates. Must be called between ImGui::NewFrame and Render.
void draw_panel(PanelState& state, const LiveState& live, OperatorClient& op, float x, float y,
                float w, float h);

// Reads ImGui's keyboard state for the shortcuts and the drive keys; `stick`
// is the gamepad's left stick (x right, y up, each in [-1, 1]) when one is
// connected. Call once per frame after draw_panel.
void handle_keys(PanelState& state, const LiveState& live, OperatorClient& op,
                 const DriveConfig& drive, double camera_azimuth_deg, double now_s,
                 std::optional<std::array<float, 2>> stick = std::nullopt);

// Desired world-frame velocity for screen-frame input (x right, y away from
// the viewer / up on the stick) seen through a camera at this azimuth.
std::array<float, 2> screen_to_world(float sx, float sy, double camera_azimuth_deg, float speed);

}  // namespace s2c::ui
