#include "ui/app.h"

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <GL/gl.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <thread>

#include "ui/gl_context.h"
#include "ui/live_state.h"
#include "ui/operator.h"
#include "ui/panel.h"
#include "ui/renderer.h"
#include "ui/scene.h"
#include "ui/video.h"

namespace s2c::ui {
namespace {

using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop = true; }

// Installs SIGINT/SIGTERM handlers for the run and restores the old ones.
struct StopSignals {
  struct sigaction old_int {}, old_term {};
  StopSignals() {
    g_stop = false;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
};

SceneSpec config_spec(const UiOptions& o) {
  SceneSpec s;
  s.game = o.rules.variant;
  s.models = {o.sim.player0 == "human" ? std::string("planar") : o.sim.player0, "human"};
  s.robot = 0;
  return s;
}

LiveOptions live_options(const UiConfig& ui) {
  LiveOptions lo;
  lo.trail_s = ui.trail_s;
  lo.plot_s = ui.plot_s;
  return lo;
}

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Frame pacing and stop conditions shared by both loops.
struct Pacer {
  const UiOptions& o;
  Clock::time_point start = Clock::now();
  int64_t drawn = 0, written = 0;
  bool done() const {
    if (g_stop) return true;
    if (o.frames > 0 && drawn >= o.frames) return true;
    if (o.duration_s > 0 && since(start) >= o.duration_s) return true;
    return false;
  }
  // How many times to write the frame just drawn: once with --frames (exact
  // counts), otherwise as many as real time asks for (late frames repeat).
  int64_t copies() const {
    if (o.frames > 0) return 1;
    const int64_t due = int64_t(since(start) * o.ui.fps) + 1;
    return std::max<int64_t>(1, due - written);
  }
  void wait_next() const {
    auto next = start + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(double(drawn) / o.ui.fps));
    std::this_thread::sleep_until(next);
  }
};

void pump(comm::Bus& bus, LiveState& live, OperatorClient& op) {
  bus.drain(10000);
  if (auto s = live.session_id()) op.set_session(*s);
}

UiRunResult run_headless(const UiOptions& o, comm::Bus& bus) {
  HeadlessGl gl;
  FieldScene scene(o.rules, o.sim, o.ui);
  Renderer r(scene, o.ui, o.width, o.height);
  r.set_realtime(true);
  r.set_default_spec(config_spec(o));
  LiveState live(live_options(o.ui));
  live.attach(bus);
  OperatorClient op(bus, o.sender.empty() ? default_sender("ui") : o.sender, o.key);
  std::unique_ptr<VideoRecorder> rec;
  if (!o.record.empty()) rec = std::make_unique<VideoRecorder>(o.record, o.width, o.height, o.ui.fps);
  StopSignals signals;
  Pacer pace{o};
  std::vector<unsigned char> rgb;
  const mjrRect vp{0, 0, o.width, o.height};
  UiRunResult res;
  try {
    while (!pace.done()) {
      pump(bus, live, op);
      FrameInfo info;
      info.now_us = comm::Bus::monotonic_us();
      info.source = o.lcm_url;
      info.recording = rec != nullptr;
      r.draw(live, vp, info);
      ++pace.drawn;
      if (rec || !o.screenshot.empty()) r.read_rgb(vp, rgb);
      if (rec)
        for (int64_t c = pace.copies(); c > 0; --c, ++pace.written) rec->add_gl_rgb(rgb);
      if (!pace.done()) pace.wait_next();
    }
  } catch (...) {
    live.detach(bus);
    if (rec) rec->close();  // keep what was recorded
    throw;
  }
  live.detach(bus);
  if (!o.screenshot.empty()) write_png_gl_rgb(o.screenshot, rgb, o.width, o.height);
  if (rec) rec->close();
  res.frames = pace.drawn;
  res.video_frames = pace.written;
  res.trial_states = live.trial_states();
  res.commands_sent = op.sent_count();
  return res;
}

// ---- window ----------------------------------------------------------------

struct Glfw {
  Glfw() {
    if (!glfwInit())
      throw std::runtime_error(
          "s2c ui: cannot open a window (no display? set DISPLAY, run under xvfb-run, or use "
          "--headless)");
  }
  ~Glfw() { glfwTerminate(); }
};

std::optional<std::array<float, 2>> gamepad_stick(bool& estop_button, bool& prev_button) {
  estop_button = false;
  for (int j = GLFW_JOYSTICK_1; j <= GLFW_JOYSTICK_LAST; ++j) {
    if (!glfwJoystickIsGamepad(j)) continue;
    GLFWgamepadstate st;
    if (!glfwGetGamepadState(j, &st)) continue;
    const bool b = st.buttons[GLFW_GAMEPAD_BUTTON_B] == GLFW_PRESS;
    estop_button = b && !prev_button;
    prev_button = b;
    // GLFW's stick y grows downwards; the panel wants y up.
    return std::array<float, 2>{st.axes[GLFW_GAMEPAD_AXIS_LEFT_X], -st.axes[GLFW_GAMEPAD_AXIS_LEFT_Y]};
  }
  return std::nullopt;
}

void read_window(int w, int h, std::vector<unsigned char>& rgb) {
  rgb.resize(size_t(w) * size_t(h) * 3);
  glReadBuffer(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, rgb.data());
}

UiRunResult run_window(const UiOptions& o, comm::Bus& bus) {
  Glfw glfw;
  glfwWindowHint(GLFW_RESIZABLE, o.record.empty() ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_SAMPLES, 0);
  GLFWwindow* win = glfwCreateWindow(o.width, o.height, "s2c ui - operator console", nullptr, nullptr);
  if (!win)
    throw std::runtime_error("s2c ui: GLFW could not create a " + std::to_string(o.width) + "x" +
                             std::to_string(o.height) + " OpenGL window");
  struct WinGuard {
    GLFWwindow* w;
    ~WinGuard() { glfwDestroyWindow(w); }
  } win_guard{win};
  glfwMakeContextCurrent(win);
  glfwSwapInterval(0);  // the pacer keeps the rate

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  struct ImGuiGuard {
    bool gl = false, glfw = false;
    ~ImGuiGuard() {
      if (gl) ImGui_ImplOpenGL3_Shutdown();
      if (glfw) ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext();
    }
  } imgui_guard;
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsDark();
  imgui_guard.glfw = ImGui_ImplGlfw_InitForOpenGL(win, true);
  imgui_guard.gl = ImGui_ImplOpenGL3_Init("#version 130");
  if (!imgui_guard.glfw || !imgui_guard.gl)
    throw std::runtime_error("s2c ui: ImGui could not initialise its GLFW/OpenGL3 backends");

  int fw = 0, fh = 0;
  glfwGetFramebufferSize(win, &fw, &fh);
  auto panel_width = [](int w) { return std::min(380, std::max(240, w / 3)); };
  FieldScene scene(o.rules, o.sim, o.ui);
  Renderer r(scene, o.ui, std::max(fw - panel_width(fw), 64), std::max(fh, 64));
  r.use_window(true);
  r.set_realtime(true);
  r.set_default_spec(config_spec(o));
  LiveState live(live_options(o.ui));
  live.attach(bus);
  OperatorClient op(bus, o.sender.empty() ? default_sender("ui") : o.sender, o.key);
  PanelState panel;
  std::unique_ptr<VideoRecorder> rec;
  if (!o.record.empty()) rec = std::make_unique<VideoRecorder>(o.record, fw & ~1, fh & ~1, o.ui.fps);
  StopSignals signals;
  Pacer pace{o};
  std::vector<unsigned char> rgb;
  bool pad_prev = false;
  int shots = 0;
  UiRunResult res;
  try {
    while (!pace.done() && !glfwWindowShouldClose(win) && !panel.quit) {
      glfwPollEvents();
      pump(bus, live, op);
      glfwGetFramebufferSize(win, &fw, &fh);
      if (fw < 32 || fh < 32) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        continue;
      }
      const int panel_w = panel_width(fw);
      const mjrRect field{0, 0, fw - panel_w, fh};
      FrameInfo info;
      info.now_us = comm::Bus::monotonic_us();
      info.source = o.lcm_url;
      info.recording = rec != nullptr;
      glViewport(0, 0, fw, fh);
      glClearColor(0.1f, 0.1f, 0.12f, 1.f);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      r.draw(live, field, info);

      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      int ww = 0, wh = 0;
      glfwGetWindowSize(win, &ww, &wh);
      const float sx = fw > 0 ? float(ww) / float(fw) : 1.f;
      draw_panel(panel, live, op, float(fw - panel_w) * sx, 0, float(panel_w) * sx, float(wh));
      bool pad_estop = false;
      auto stick = gamepad_stick(pad_estop, pad_prev);
      if (pad_estop) PanelActions(panel, live, op).estop();
      handle_keys(panel, live, op, o.ui.drive, o.ui.camera.azimuth, since(pace.start), stick);
      if (panel.toggle_inset) {
        r.overlays().inset = !r.overlays().inset;
        panel.toggle_inset = false;
      }
      ImGui::Render();
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      ++pace.drawn;

      const bool want_shot = panel.screenshot;
      if (rec || want_shot || !o.screenshot.empty()) read_window(fw, fh, rgb);
      if (rec) {
        // The window cannot be resized while recording; crop to even sizes.
        std::vector<unsigned char> crop;
        const int vw = fw & ~1, vh = fh & ~1;
        crop.resize(size_t(vw) * size_t(vh) * 3);
        for (int y = 0; y < vh; ++y)
          std::copy_n(rgb.begin() + long(size_t(y) * size_t(fw) * 3), size_t(vw) * 3,
                      crop.begin() + long(size_t(y) * size_t(vw) * 3));
        for (int64_t c = pace.copies(); c > 0; --c, ++pace.written) rec->add_gl_rgb(crop);
      }
      if (want_shot) {
        panel.screenshot = false;
        std::string path = o.screenshot.empty()
                               ? "s2c-ui-" + std::to_string(++shots) + ".png"
                               : o.screenshot.substr(0, o.screenshot.size() - 4) + "-" +
                                     std::to_string(++shots) + ".png";
        write_png_gl_rgb(path, rgb, fw, fh);
        panel.message = "screenshot " + path;
      }
      glfwSwapBuffers(win);
      if (!pace.done()) pace.wait_next();
    }
  } catch (...) {
    live.detach(bus);
    if (rec) rec->close();
    throw;
  }
  live.detach(bus);
  if (!o.screenshot.empty() && !rgb.empty()) write_png_gl_rgb(o.screenshot, rgb, fw, fh);
  if (rec) rec->close();
  res.frames = pace.drawn;
  res.video_frames = pace.written;
  res.trial_states = live.trial_states();
  res.commands_sent = op.sent_count();
  return res;
}

}  // namespace

UiRunResult run_ui(const UiOptions& o, comm::Bus& bus) {
  return o.headless ? run_headless(o, bus) : run_window(o, bus);
}

}  // namespace s2c::ui
