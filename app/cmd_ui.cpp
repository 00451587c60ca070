// `s2c ui`: the operator UI on an LCM URL, in a window with the operator
// panel or headless into PNG / MP4 (ui/app.h).
#include <cstdio>

#include "app/commands.h"
#include "app/config.h"
#include "backend/base/error.h"
#include "backend/comm/auth.h"
#include "backend/comm/bus.h"
#include "ui/app.h"
#include "ui/config.h"

namespace s2c::app {
namespace {

struct UiCmdOptions {
  ConfigOptions cfg;
  std::string lcm, record, screenshot, key, sender;
  std::vector<std::string> skins;
  bool headless = false;
  int width = 1280, height = 720;
  double duration = 0;
  int64_t frames = 0;
};

void run(const UiCmdOptions& o) {
  if (o.width < 64 || o.width > 4096) throw_input("--width", "width", std::to_string(o.width), "expected 64..4096");
  if (o.height < 64 || o.height > 4096)
    throw_input("--height", "height", std::to_string(o.height), "expected 64..4096");
  if (o.duration < 0) throw_input("--duration", "duration", std::to_string(o.duration), "expected >= 0 s");
  if (o.frames < 0) throw_input("--frames", "frames", std::to_string(o.frames), "expected >= 0");
  Config c;
  load_config(o.cfg, c);
  ui::UiOptions u;
  u.lcm_url = o.lcm;
  u.headless = o.headless;
  u.record = o.record;
  u.screenshot = o.screenshot;
  u.width = o.width;
  u.height = o.height;
  u.duration_s = o.duration;
  u.frames = o.frames;
  u.sender = o.sender;
  if (!o.key.empty()) u.key = comm::HmacKey::from_file(o.key);
  u.rules = c.game;
  u.sim = c.sim;
  u.ui = c.ui;
  for (const auto& s : o.skins) u.ui.skins.push_back(ui::parse_skin_flag(s));
  comm::Bus bus(o.lcm);
  auto res = ui::run_ui(u, bus);
  std::printf("s2c ui: %lld frames, %lld TRIAL_STATE messages, %lld commands sent\n",
              (long long)res.frames, (long long)res.trial_states, (long long)res.commands_sent);
  if (!o.record.empty())
    std::printf("  video: %s (%lld frames at %g fps)\n", o.record.c_str(), (long long)res.video_frames,
                u.ui.fps);
  if (!o.screenshot.empty()) std::printf("  screenshot: %s\n", o.screenshot.c_str());
}

}  // namespace

void add_ui_command(CLI::App& app) {
  static UiCmdOptions o;
  auto* cmd = app.add_subcommand(
      "ui", "Operator UI: the field, filter interventions and score, live in a window or headless");
  add_config_options(cmd, o.cfg, "game, sim and ui settings (field size, camera, overlays)");
  cmd->add_option("--lcm", o.lcm, "LCM URL of the console (memq://, udpm://...)")->required();
  cmd->add_flag("--headless", o.headless, "no window: render offscreen (EGL)");
  cmd->add_option("--record", o.record, "write the frames to this MP4 (real-time pacing)");
  cmd->add_option("--screenshot", o.screenshot, "write the last frame to this PNG at exit");
  cmd->add_option("--width", o.width, "frame / window width (pixels)")->capture_default_str();
  cmd->add_option("--height", o.height, "frame / window height (pixels)")->capture_default_str();
  auto* dur = cmd->add_option("--duration", o.duration, "stop after this many seconds (0: never)");
  cmd->add_option("--frames", o.frames, "stop after this many frames (0: never)")->excludes(dur);
  cmd->add_option("--key", o.key, "HMAC key file for signing operator commands");
  cmd->add_option("--sender", o.sender, "sender name in operator commands (default: ui:user@host:pid)");
  cmd->add_option("--skin", o.skins,
                  "mesh skin: FILE or robot=FILE or target=T,file=F,scale=S,offset=x:y:z,"
                  "rotation=rx:ry:rz,rgba=r:g:b:a,hide=true (repeatable)");
  cmd->footer(
      "Keys: Space/Esc e-stop, Shift+R reset e-stop, A arm, S start, X abort, N note, E export,\n"
      "H human drive (arrows, Shift sprint; gamepad left stick, B e-stop), C inset, P screenshot,\n"
      "Ctrl+Q quit. See docs/UI.md.");
  cmd->callback([] { run(o); });
}

void add_ctl_command(CLI::App& app);
void add_render_command(CLI::App& app);

// `s2c ui`, `s2c ctl` and `s2c render`: the operator UI's commands (ui/).
void add_ui_commands(CLI::App& app) {
  add_ui_command(app);
  add_ctl_command(app);
  add_render_command(app);
}

}  // namespace s2c::app
