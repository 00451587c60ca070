#include "ui/panel.h"

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace s2c::ui {
namespace {

using RE = s2c_lcm::round_event_t;

bool item_getter(void* data, int idx, const char** out) {
  auto* v = static_cast<const std::vector<std::string>*>(data);
  if (idx < 0 || idx >= int(v->size())) return false;
  *out = (*v)[size_t(idx)].c_str();
  return true;
}

void remember(PanelState& s, const std::string& label) {
  ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  s.rects[label] = {a.x, a.y, b.x, b.y};
}

bool button(PanelState& s, const char* label, ImVec2 size = ImVec2(0, 0), bool enabled = true) {
  if (!enabled) {
    ImGui::PushStyleVar(ImGuiStyleVar_Alpha, ImGui::GetStyle().Alpha * 0.45f);
  }
  bool pressed = ImGui::Button(label, size);
  if (!enabled) ImGui::PopStyleVar();
  std::string key = label;
  if (auto p = key.find("##"); p != std::string::npos) key = key.substr(0, p);
  remember(s, key);
  return pressed && enabled;
}

const char* event_name(int8_t k) {
  switch (k) {
    case RE::ARMED: return "armed";
    case RE::STARTED: return "started";
    case RE::FINISHED: return "finished";
    case RE::ABORTED: return "aborted";
    case RE::ANNOTATED: return "annotated";
    case RE::ESTOP: return "E-STOP";
    case RE::EXPORTED: return "exported";
    default: return "?";
  }
}

}  // namespace

std::vector<std::string> roles_for(const std::string& game) {
  if (game == "asymmetric") return {"attacker", "defender"};
  return {"player0", "player1"};
}

const std::vector<std::string>& outcome_choices() {
  static const std::vector<std::string> v = {"", "robot", "human", "draw", "void"};
  return v;
}

const std::vector<std::string>& export_formats() {
  static const std::vector<std::string> v = {"csv", "json", "report"};
  return v;
}

std::string PanelActions::game() const {
  if (live_.has_status() && !live_.status().game.empty()) return live_.status().game;
  if (live_.has_trial() && !live_.trial().game.empty()) return live_.trial().game;
  return "symmetric";
}

std::vector<std::string> PanelActions::methods() const {
  if (!live_.has_status()) return {};
  return live_.status().methods;
}

void PanelActions::report(bool ok, const std::string& what) {
  if (ok) s_.message = "sent " + what;
  else if (!op_.session()) s_.message = "not sent (" + what + "): no CONSOLE_STATUS yet";
  else s_.message = "not sent (" + what + "): LCM publish failed";
}

void PanelActions::arm() {
  const auto roles = roles_for(game());
  const auto ms = methods();
  if (ms.empty()) {
    s_.message = "cannot arm: the console announced no methods";
    return;
  }
  const std::string& role = roles[size_t(std::clamp(s_.role, 0, int(roles.size()) - 1))];
  const std::string& method = ms[size_t(std::clamp(s_.method, 0, int(ms.size()) - 1))];
  report(op_.arm(role, method), "arm " + role + " " + method);
}
void PanelActions::start() { report(op_.start(), "start"); }
void PanelActions::abort() { report(op_.abort(), "abort"); }
void PanelActions::estop() { report(op_.estop(), "E-STOP"); }
void PanelActions::reset_estop() { report(op_.reset_estop(), "reset e-stop"); }

void PanelActions::annotate() {
  const auto& oc = outcome_choices();
  const std::string& outcome = oc[size_t(std::clamp(s_.outcome, 0, int(oc.size()) - 1))];
  const int32_t round = live_.last_round_id();
  bool ok = op_.annotate(round, s_.note, outcome);
  report(ok, "annotation of round " + (round ? std::to_string(round) : std::string("(last)")));
  if (ok) {
    s_.note[0] = 0;
    s_.outcome = 0;
  }
}

void PanelActions::export_trials() {
  const auto& f = export_formats();
  const std::string& fmt = f[size_t(std::clamp(s_.format, 0, int(f.size()) - 1))];
  report(op_.export_trials(fmt), "export " + fmt);
}

void PanelActions::drive(std::array<float, 2> v, double now_s, double rate_hz) {
  const bool moving = std::hypot(v[0], v[1]) > 1e-3f;
  s_.drive_v = v;
  if (moving) {
    if (now_s - s_.drive_last_sent >= 1.0 / rate_hz) {
      if (op_.human_input(v[0], v[1])) s_.drive_last_sent = now_s;
    }
  } else if (s_.drive_moving) {
    op_.human_input(0, 0);
    s_.drive_last_sent = now_s;
  }
  s_.drive_moving = moving;
}

std::array<float, 2> screen_to_world(float sx, float sy, double azimuth_deg, float speed) {
  const double a = azimuth_deg * M_PI / 180.0;
  // Camera forward on the ground (cos a, sin a); screen right = (sin a, -cos a).
  double x = sx * std::sin(a) + sy * std::cos(a);
  double y = -sx * std::cos(a) + sy * std::sin(a);
  double n = std::hypot(x, y);
  if (n > 1) x /= n, y /= n;  // diagonal keys: not faster than straight
  return {float(speed * x), float(speed * y)};
}

void draw_panel(PanelState& s, const LiveState& live, OperatorClient& op, float x, float y, float w,
                float h) {
  PanelActions act(s, live, op);
  ImGui::SetNextWindowPos(ImVec2(x, y));
  ImGui::SetNextWindowSize(ImVec2(w, h));
  ImGui::Begin("Operator", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoSavedSettings);
  const float full = ImGui::GetContentRegionAvail().x;

  // The e-stop first, big and red.
  ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.80f, 0.05f, 0.05f, 1.f));
  ImGui::PushStyleColor(ImGuiCol_ButtonHovered, ImVec4(0.95f, 0.15f, 0.10f, 1.f));
  ImGui::PushStyleColor(ImGuiCol_ButtonActive, ImVec4(1.00f, 0.30f, 0.20f, 1.f));
  if (button(s, "E-STOP##big", ImVec2(full, 64))) act.estop();
  ImGui::PopStyleColor(3);
  if (button(s, "Reset e-stop", ImVec2(full, 0))) act.reset_estop();
  ImGui::Separator();

  // Console state.
  if (live.has_status()) {
    const auto& st = live.status();
    ImGui::Text("Console: %s%s  session %lld", st.state.c_str(), st.twin ? " (twin)" : "",
                static_cast<long long>(st.session_id));
    ImGui::Text("Game %s  robot %s  %s", st.game.c_str(), st.robot_model.c_str(),
                op.signing() ? "HMAC on" : (st.hmac_required ? "HMAC REQUIRED (no --key)" : ""));
    if (st.io_errors > 0)
      ImGui::TextColored(ImVec4(1, 0.3f, 0.2f, 1), "I/O errors %d: %s", st.io_errors, st.io_error.c_str());
    if (st.action_faults > 0)
      ImGui::TextColored(ImVec4(1, 0.3f, 0.2f, 1), "Non-finite actions replaced: %d", st.action_faults);
  } else {
    ImGui::TextColored(ImVec4(1, 0.7f, 0.2f, 1), "No CONSOLE_STATUS yet");
  }
  ImGui::Separator();

  // Round: role, method, arm / start / abort.
  const auto roles = roles_for(act.game());
  const auto methods = act.methods();
  s.role = std::clamp(s.role, 0, int(roles.size()) - 1);
  ImGui::SetNextItemWidth(full * 0.6f);
  ImGui::Combo("Role", &s.role, item_getter, const_cast<std::vector<std::string>*>(&roles),
               int(roles.size()));
  remember(s, "Role");
  if (!methods.empty()) {
    s.method = std::clamp(s.method, 0, int(methods.size()) - 1);
    ImGui::SetNextItemWidth(full * 0.6f);
    ImGui::Combo("Method", &s.method, item_getter,
                 const_cast<std::vector<std::string>*>(&methods), int(methods.size()));
    remember(s, "Method");
  } else {
    ImGui::TextDisabled("Method: (none announced)");
  }
  const float third = (full - 2 * ImGui::GetStyle().ItemSpacing.x) / 3;
  if (button(s, "Arm", ImVec2(third, 32), !methods.empty())) act.arm();
  ImGui::SameLine();
  if (button(s, "Start", ImVec2(third, 32))) act.start();
  ImGui::SameLine();
  if (button(s, "Abort", ImVec2(third, 32))) act.abort();
  ImGui::Separator();

  // Annotation of the last round.
  const int32_t last = live.last_round_id();
  if (last) ImGui::Text("Annotate round %d", last);
  else ImGui::Text("Annotate the last round");
  if (s.focus_note) {
    ImGui::SetKeyboardFocusHere();
    s.focus_note = false;
  }
  ImGui::SetNextItemWidth(full);
  ImGui::InputText("##note", s.note, sizeof s.note);
  remember(s, "Note");
  const auto& oc = outcome_choices();
  std::vector<std::string> oc_labels = oc;
  oc_labels[0] = "(keep outcome)";
  ImGui::SetNextItemWidth(full * 0.6f);
  ImGui::Combo("Override", &s.outcome, item_getter, &oc_labels, int(oc_labels.size()));
  remember(s, "Override");
  if (button(s, "Annotate", ImVec2(full, 0))) act.annotate();
  ImGui::Separator();

  const auto& fm = export_formats();
  ImGui::SetNextItemWidth(full * 0.4f);
  ImGui::Combo("##format", &s.format, item_getter, const_cast<std::vector<std::string>*>(&fm),
               int(fm.size()));
  remember(s, "Format");
  ImGui::SameLine();
  if (button(s, "Export", ImVec2(-1, 0))) act.export_trials();
  ImGui::Separator();

  ImGui::Checkbox("Drive the human (H, arrows)", &s.drive);
  remember(s, "Drive");
  if (s.drive)
    ImGui::Text("human command %+.2f %+.2f m/s", s.drive_v[0], s.drive_v[1]);
  ImGui::Separator();

  if (!s.message.empty()) ImGui::TextWrapped("%s", s.message.c_str());
  // Recent round events, newest first.
  int shown = 0;
  for (auto it = live.events().rbegin(); it != live.events().rend() && shown < 6; ++it, ++shown) {
    std::string line = "round " + std::to_string(it->round_id) + " " + event_name(it->kind);
    if (!it->winner.empty()) line += ": " + it->winner;
    if (!it->cause.empty()) line += " (" + it->cause + ")";
    if (!it->reason.empty()) line += " - " + it->reason;
    ImGui::TextWrapped("%s", line.c_str());
  }
  if (live.has_status())
    for (const auto& j : live.status().jobs) {
      ImGui::Text("job %d %s: %s", j.job_id, j.kind.c_str(), j.state.c_str());
      ImGui::ProgressBar(std::clamp(j.progress, 0.f, 1.f), ImVec2(-1, 0));
    }
  ImGui::TextDisabled("Space/Esc e-stop  A arm  S start  X abort");
  ImGui::TextDisabled("N note  E export  H drive  C inset  P shot");
  ImGui::End();
}

void handle_keys(PanelState& s, const LiveState& live, OperatorClient& op, const DriveConfig& drive,
                 double camera_azimuth_deg, double now_s, std::optional<std::array<float, 2>> stick) {
  PanelActions act(s, live, op);
  ImGuiIO& io = ImGui::GetIO();
  const bool typing = io.WantTextInput;
  auto pressed = [](int key) { return ImGui::IsKeyPressed(key, false); };

  if (pressed(GLFW_KEY_ESCAPE) || (!typing && pressed(GLFW_KEY_SPACE))) act.estop();
  if (io.KeyCtrl && pressed(GLFW_KEY_Q)) s.quit = true;
  if (!typing && !io.KeyCtrl) {
    if (io.KeyShift && pressed(GLFW_KEY_R)) act.reset_estop();
    if (pressed(GLFW_KEY_A)) act.arm();
    if (pressed(GLFW_KEY_S)) act.start();
    if (pressed(GLFW_KEY_X)) act.abort();
    if (pressed(GLFW_KEY_E)) act.export_trials();
    if (pressed(GLFW_KEY_N)) s.focus_note = true;
    if (pressed(GLFW_KEY_H)) s.drive = !s.drive;
    if (pressed(GLFW_KEY_C)) s.toggle_inset = true;
    if (pressed(GLFW_KEY_P)) s.screenshot = true;
  }

  if (!s.drive) {
    if (s.drive_moving) act.drive({0, 0}, now_s, drive.rate_hz);
    return;
  }
  float sx = 0, sy = 0;
  if (!typing) {
    sx = float(ImGui::IsKeyDown(GLFW_KEY_RIGHT)) - float(ImGui::IsKeyDown(GLFW_KEY_LEFT));
    sy = float(ImGui::IsKeyDown(GLFW_KEY_UP)) - float(ImGui::IsKeyDown(GLFW_KEY_DOWN));
  }
  float speed = float(io.KeyShift ? drive.sprint : drive.speed);
  if (sx == 0 && sy == 0 && stick) {
    float ax = (*stick)[0], ay = (*stick)[1];
    float mag = std::hypot(ax, ay);
    if (mag > drive.deadzone) {
      // Rescale so the dead zone's edge is zero speed.
      float k = std::min(1.f, (mag - float(drive.deadzone)) / (1.f - float(drive.deadzone))) / mag;
      sx = ax * k;
      sy = ay * k;
      speed = float(drive.speed);
    }
  }
  std::array<float, 2> v{0, 0};
  if (sx != 0 || sy != 0) {
    // Keys give unit steps; the stick keeps its magnitude.
    const float n = std::hypot(sx, sy);
    const float mag = std::min(1.f, n);
    auto dir = screen_to_world(sx / n, sy / n, camera_azimuth_deg, 1.f);
    v = {dir[0] * mag * speed, dir[1] * mag * speed};
  }
  act.drive(v, now_s, drive.rate_hz);
}

}  // namespace s2c::ui
