// `s2c bench render`: frames per second of the operator UI's drawing code,
// headless (EGL), at 640x480 and 1280x720, with every overlay on (trails of
// 10 s, intervention markers, tint, gauges, scoreboard, link health with a
// job, three live plots, the top-down inset, the banner) and the pixels read
// back, as `s2c ui --headless` and `s2c render` do per frame. In the same run,
// MuJoCo's plain mjr_render of the same scene (same model, camera, flags) and
// read-back is the reference; also full frames with shadows forced on, and
// full frames encoded to MP4.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <unistd.h>

#include "app/bench.h"
#include "backend/comm/messages.h"
#include "ui/gl_context.h"
#include "ui/live_state.h"
#include "ui/renderer.h"
#include "ui/scene.h"
#include "ui/video.h"

namespace s2c::app {
namespace {

struct RenderBenchOptions {
  std::string robot = "go2";
};
RenderBenchOptions g_opt;

ui::HeadlessGl& gl() {
  static ui::HeadlessGl ctx;
  ctx.make_current();
  return ctx;
}

// 10 s of a round: the robot weaves towards the line, the filter projects and
// falls back now and then, the human runs across; plus a console status with
// links and a job.
void fill(ui::LiveState& live, int64_t& now_us) {
  using TS = s2c_lcm::trial_state_t;
  const int64_t t0 = 1'700'000'000'000'000;
  for (int i = 0; i <= 500; ++i) {
    const double t = i * 0.02;
    TS m{};
    m.utime = t0 + int64_t(i) * 20'000;
    m.session_id = 1;
    m.round_id = 4;
    m.phase = TS::PHASE_RUNNING;
    m.tick = i;
    m.clock_s = float(t);
    m.time_left_s = float(10 - t);
    m.game = "asymmetric";
    m.method = "s2c";
    m.robot_role = "attacker";
    m.robot_model = g_opt.robot;
    m.robot.position[0] = float(-1.4 + 0.3 * t);
    m.robot.position[1] = float(0.8 * std::sin(0.9 * t));
    m.robot.position[2] = 0.3f;
    m.robot.yaw = float(0.5 * std::cos(0.9 * t));
    m.robot.orientation[0] = std::cos(0.5f * m.robot.yaw);
    m.robot.orientation[3] = std::sin(0.5f * m.robot.yaw);
    m.human.position[0] = float(0.75 - 0.05 * t);
    m.human.position[1] = float(1.2 * std::sin(0.6 * t + 1));
    m.human.position[2] = 0.9f;
    m.human.yaw = 3.1f;
    if (g_opt.robot == "go2") {
      for (int j = 0; j < 12; ++j)
        m.joint_position.push_back(float((j % 3 == 0 ? 0.1 : j % 3 == 1 ? 0.9 : -1.6) +
                                         0.3 * std::sin(8 * t + j)));
    }
    const int phase = (i / 25) % 4;
    m.filter.mode = int8_t(phase == 1 ? 1 : phase == 3 ? 2 : 0);
    m.filter.q_hat = float(0.4 * std::sin(t));
    m.filter.value = float(0.5 + 0.2 * std::cos(t));
    m.filter.threshold = 0.3f * m.filter.value;
    m.robot.margin_solo = float(0.6 + 0.2 * std::sin(t));
    m.robot.margin_coupled = float(0.4 + 0.3 * std::cos(1.3 * t));
    m.human.margin_solo = 0.7f;
    m.human.margin_coupled = 0.9f;
    m.robot.hull_distance = float(1.0 + 0.5 * std::sin(0.7 * t));
    m.rounds_played = 3;
    m.robot_wins = 2;
    m.human_wins = 1;
    m.robot_safe_rounds = 3;
    m.touchdowns = 2;
    m.timeouts = 1;
    m.human_speed = float(1.5 + std::sin(2 * t));
    m.human_peak_speed = 2.6f;
    m.interventions = i / 50;
    now_us = m.utime;
    live.on_trial_state(m, now_us);
  }
  s2c_lcm::console_status_t s{};
  s.utime = now_us;
  s.session_id = 1;
  s.state = "running";
  s.game = "asymmetric";
  s.robot_model = g_opt.robot;
  s.methods = {"s2c", "ppo_lag", "cpo"};
  s.twin = true;
  for (const char* ch : {"ROBOT_STATE", "TRACKER_POSE", "OPERATOR_CMD"}) {
    s2c_lcm::link_health_t l{};
    l.channel = ch;
    l.rate_hz = 50;
    l.age_ms = 12;
    l.received = 500;
    s.links.push_back(l);
  }
  s.tick_median_us = 310;
  s.tick_p99_us = 820;
  s.tick_max_us = 1400;
  s.period_jitter_us = 45;
  s2c_lcm::job_status_t j{};
  j.job_id = 2;
  j.kind = "train";
  j.state = "running";
  j.progress = 0.42f;
  j.line = "iter 420/1000  1.2e4 steps/s  ETA 8m";
  s.jobs.push_back(j);
  live.on_console_status(s, now_us);
}

enum class Mode { full, plain, shadows, record };

void frames(benchmark::State& st, Mode mode, int w, int h) {
  gl();
  game::Rules rules;
  rules.variant = "asymmetric";
  sim::SimConfig sim;
  ui::UiConfig cfg;
  if (mode == Mode::shadows) cfg.quality.shadows = "on";
  ui::FieldScene scene(rules, sim, cfg);
  ui::Renderer r(scene, cfg, w, h);
  r.set_realtime(true);  // as `s2c ui`: shadows "auto" are off on software GL
  ui::LiveState live;
  ui::FrameInfo info;
  fill(live, info.now_us);
  const mjrRect vp{0, 0, w, h};
  std::vector<unsigned char> rgb;
  std::unique_ptr<ui::VideoRecorder> rec;
  const std::string video = (std::filesystem::temp_directory_path() /
                             ("s2c_bench_render_" + std::to_string(::getpid()) + ".mp4"))
                                .string();
  if (mode == Mode::record) rec = std::make_unique<ui::VideoRecorder>(video, w, h, 25);
  // The first frame builds the world and the GL resources: untimed.
  r.draw(live, vp, info);
  auto frame = [&] {
    if (mode == Mode::plain) r.draw_plain(vp);
    else r.draw(live, vp, info);
    r.read_rgb(vp, rgb);
    if (rec) rec->add_gl_rgb(rgb);
    benchmark::DoNotOptimize(rgb.data());
  };
  frame();
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : st) frame();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  st.counters["fps"] = double(st.iterations()) / s;
  st.counters["shadows"] = r.shadows() ? 1 : 0;
  if (rec) rec->discard();
}

void register_all() {
  const std::pair<int, int> sizes[] = {{640, 480}, {1280, 720}};
  for (auto [w, h] : sizes) {
    const std::string sz = std::to_string(w) + "x" + std::to_string(h);
    for (auto [name, mode] : {std::pair{"full", Mode::full}, std::pair{"plain", Mode::plain},
                              std::pair{"full_shadows", Mode::shadows},
                              std::pair{"full_record", Mode::record}}) {
      benchmark::RegisterBenchmark(("render/" + std::string(name) + "/" + sz).c_str(),
                                   [mode = mode, w = w, h = h](benchmark::State& st) {
                                     frames(st, mode, w, h);
                                   })
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
}

double fps_of(const BenchResults& res, const std::string& name) {
  const BenchResult* r = find_result(res, name);
  if (!r) return -1;
  auto it = r->counters.find("fps");
  return it == r->counters.end() ? -1 : it->second;
}

void summarize(const BenchResults& res) {
  double load[3] = {0, 0, 0};
  getloadavg(load, 3);
  std::printf("\nrender: %s, robot %s, %ld cores, load average %.2f\n", gl().renderer().c_str(),
              g_opt.robot.c_str(), sysconf(_SC_NPROCESSORS_ONLN), load[0]);
  std::printf("  %-10s %10s %10s %11s %13s %12s\n", "size", "full fps", "plain fps", "full/plain",
              "shadows fps", "record fps");
  for (const char* sz : {"640x480", "1280x720"}) {
    const double full = fps_of(res, std::string("render/full/") + sz);
    const double plain = fps_of(res, std::string("render/plain/") + sz);
    const double sh = fps_of(res, std::string("render/full_shadows/") + sz);
    const double rec = fps_of(res, std::string("render/full_record/") + sz);
    if (full < 0 && plain < 0 && sh < 0 && rec < 0) continue;
    auto num = [](double v, int w, const char* f) {
      char b[32];
      if (v < 0) std::snprintf(b, sizeof b, "%*s", w, "-");
      else std::snprintf(b, sizeof b, f, w, v);
      return std::string(b);
    };
    std::printf("  %-10s %s %s %s %s %s\n", sz, num(full, 10, "%*.1f").c_str(),
                num(plain, 10, "%*.1f").c_str(),
                num(full > 0 && plain > 0 ? full / plain : -1, 11, "%*.2f").c_str(),
                num(sh, 13, "%*.1f").c_str(), num(rec, 12, "%*.1f").c_str());
  }
  const double goal = fps_of(res, "render/full/640x480");
  if (goal >= 0)
    std::printf("  goal: >= 30 fps at 640x480 with every overlay on: %s (%.1f fps)\n",
                goal >= 30 ? "met" : "MISSED", goal);
  std::printf("  (plain: MuJoCo's mjr_render of the same scene and read-back, no overlays or inset;\n"
              "   shadows: quality.shadows=on, which `auto` turns off for live frames on software GL)\n");
}

}  // namespace

BenchSuite bench_render() {
  BenchSuite s;
  s.name = "render";
  s.help = "Operator UI frames per second, headless, with every overlay on";
  s.details =
      "Measures the operator UI's frames per second headless (EGL) at 640x480 and 1280x720\n"
      "with every overlay on and the pixels read back (what `s2c ui --headless` and\n"
      "`s2c render` do per frame); beside each, MuJoCo's plain mjr_render of the same scene\n"
      "as the reference, full frames with shadows forced on, and full frames encoded to MP4.\n"
      "Goal: >= 30 fps at 640x480 on a 2-core machine with Mesa llvmpipe.";
  s.add_options = [](CLI::App& cmd) {
    cmd.add_option("--robot", g_opt.robot, "robot model drawn: go2 | planar")
        ->check(CLI::IsMember({"go2", "planar"}))
        ->capture_default_str();
  };
  s.register_benchmarks = register_all;
  s.summarize = summarize;
  return s;
}

}  // namespace s2c::app
