// `s2c bench tracker`: the overhead-camera tracker (hardware/tracker) on
// frames rendered headless (app/tracker_scene.h): the planar robot (--robot
// go2: the go2, its tag on a plate on the trunk) and the human wearing tags, posed over a grid of the whole field with turning
// headings, seen by the tests' 640x480 wide-angle camera 5 m up
// (app::simulated_setup). Rendering is set
// up once and not timed. Timed per frame: the bare ArUco detector call
// (cv::aruco::detectMarkers through TagDetector::detect) as the reference,
// and the whole pipeline (detect, solvePnP per tag, tracker samples, two
// TRACKER_POSE messages published on memq://). The summary gives position
// and heading error against the scene's ground truth over the grid.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "app/bench.h"
#include "app/tracker_scene.h"
#include "backend/comm/bus.h"
#include "hardware/tracker/runner.h"
#include "ui/gl_context.h"

namespace s2c::app {
namespace {

struct TrackerBenchOptions {
  std::string robot = "planar";
};
TrackerBenchOptions g_opt;

struct Grid {
  tracker::Calibration calib;
  std::vector<cv::Mat> frames;
  std::vector<std::array<std::array<double, 4>, 2>> truth;  // per frame: robot, human (x, y, z, yaw)
  std::string renderer;
};

ui::HeadlessGl& gl() {
  static ui::HeadlessGl ctx;
  ctx.make_current();
  return ctx;
}

// Robot over a 9 x 4 grid of the field (symmetric layout, 5.2 x 3.0 m, to
// 0.2 m from the boundary), heading turning 37 degrees a cell; the human at
// the point mirrored through the centre (never the same point), heading the
// other way.
const Grid& grid() {
  static Grid g = [] {
    Grid out;
    gl();
    out.renderer = gl().renderer();
    out.calib = simulated_setup();
    if (g_opt.robot == "go2") out.calib.robot.offset = {0, 0, 0.059};  // a plate 2 mm above the trunk box
    game::Rules rules;
    rules.variant = "symmetric";
    TrackerScene scene(out.calib, rules, sim::SimConfig{}, g_opt.robot);
    out.calib.robot.height = scene.truth(0)[2];  // the trunk centre as the scene stands the robot
    const int nx = 9, ny = 4;
    int k = 0;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j, ++k) {
        const double x = -2.4 + 4.8 * i / (nx - 1), y = -1.3 + 2.6 * j / (ny - 1);
        const double yaw = std::remainder(k * 37.0 * M_PI / 180, 2 * M_PI);
        scene.pose(0, x, y, yaw);
        scene.pose(1, -x, -y, -yaw);
        out.frames.push_back(scene.frame());
        out.truth.push_back({scene.truth(0), scene.truth(1)});
      }
    return out;
  }();
  return g;
}

void bm_detect(benchmark::State& st) {
  const Grid& g = grid();
  tracker::TagDetector det(g.calib.dictionary);
  size_t i = 0, tags = 0;
  for (auto _ : st) {
    auto d = det.detect(g.frames[i++ % g.frames.size()]);
    tags += d.size();
    benchmark::DoNotOptimize(d.data());
  }
  st.counters["tags/frame"] = double(tags) / double(st.iterations());
}

void bm_pipeline(benchmark::State& st) {
  const Grid& g = grid();
  comm::Bus bus("memq://");
  tracker::TrackerRunner runner(g.calib, bus);
  size_t i = 0, valid = 0;
  for (auto _ : st) {
    const auto s = runner.process(g.frames[i++ % g.frames.size()], tracker::wall_us());
    valid += size_t(s[0].valid) + size_t(s[1].valid);
    if (i % 64 == 0) {
      st.PauseTiming();
      bus.drain();  // memq:// queues until handled
      st.ResumeTiming();
    }
  }
  st.counters["valid/frame"] = double(valid) / double(st.iterations());
}

void register_all() {
  benchmark::RegisterBenchmark("tracker/detect/640x480", bm_detect)->Unit(benchmark::kMillisecond)->UseRealTime();
  benchmark::RegisterBenchmark("tracker/pipeline/640x480", bm_pipeline)->Unit(benchmark::kMillisecond)->UseRealTime();
}

struct Stat {
  std::vector<double> v;
  double mean() const {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0 : s / double(v.size());
  }
  double max() const { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }
  double p95() const {
    if (v.empty()) return 0;
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    return s[std::min(s.size() - 1, size_t(std::ceil(0.95 * double(s.size()))) - 1)];
  }
};

void summarize(const BenchResults& res) {
  const Grid& g = grid();
  tracker::TagDetector det(g.calib.dictionary);
  Stat pos[2], head[2], z[2], zs[2];
  int seen[2] = {0, 0};
  for (size_t f = 0; f < g.frames.size(); ++f) {
    const auto s = tracker::track(det.detect(g.frames[f]), g.calib);
    for (int k = 0; k < 2; ++k) {
      if (!s[size_t(k)].valid) continue;
      ++seen[k];
      const auto& t = g.truth[f][size_t(k)];
      pos[k].v.push_back(100 * std::hypot(s[size_t(k)].x - t[0], s[size_t(k)].y - t[1]));
      z[k].v.push_back(100 * std::fabs(s[size_t(k)].z - t[2]));
      zs[k].v.push_back(100 * std::fabs(s[size_t(k)].z_solved - t[2]));
      head[k].v.push_back(std::fabs(std::remainder(s[size_t(k)].yaw - t[3], 2 * M_PI)) * 180 / M_PI);
    }
  }
  double load[3] = {0, 0, 0};
  getloadavg(load, 3);
  std::printf("\ntracker: %zu frames %dx%d (%s), %ld cores, load average %.2f; robot %s; %s tags %.2f m, "
              "camera %.1f m up, f = %.0f px\n",
              g.frames.size(), g.calib.width, g.calib.height, g.renderer.c_str(), sysconf(_SC_NPROCESSORS_ONLN),
              load[0], g_opt.robot.c_str(), g.calib.dictionary.c_str(), g.calib.tag_size, g.calib.position[2],
              g.calib.fx);
  std::printf("  %-7s %7s %24s %24s %14s %20s\n", "tracker", "seen", "xy error cm mean/p95/max",
              "heading deg mean/p95/max", "z cm mean/max", "solvePnP z cm mean/max");
  for (int k = 0; k < 2; ++k)
    std::printf("  %-7s %3d/%-3zu %8.2f %6.2f %6.2f %10.2f %6.2f %6.2f %8.2f %5.2f %14.2f %5.2f\n",
                k == 0 ? "robot" : "human", seen[k], g.frames.size(), pos[k].mean(), pos[k].p95(), pos[k].max(),
                head[k].mean(), head[k].p95(), head[k].max(), z[k].mean(), z[k].max(), zs[k].mean(), zs[k].max());
  std::printf("  (z: the mount's height, what is published; solvePnP z: the tag's own solved distance,\n"
              "   which a 20-pixel tag gives to several centimetres)\n");
  const BenchResult* d = find_result(res, "tracker/detect/640x480");
  const BenchResult* p = find_result(res, "tracker/pipeline/640x480");
  if (d && p) {
    std::printf("  ms per frame: detector alone %.2f, whole pipeline %.2f (pipeline / detector %.2f)\n",
                d->seconds * 1e3, p->seconds * 1e3, p->seconds / d->seconds);
    std::printf("  goal: <= 10 ms per 640x480 frame (whole pipeline): %s\n",
                p->seconds * 1e3 <= 10 ? "met" : "MISSED");
  }
  const bool acc = seen[0] == int(g.frames.size()) && seen[1] == int(g.frames.size()) && pos[0].max() <= 2 &&
                   pos[1].max() <= 2 && head[0].max() <= 2 && head[1].max() <= 2;
  std::printf("  goal: every tag seen, xy error <= 2 cm and heading <= 2 deg everywhere: %s\n",
              acc ? "met" : "MISSED");
}

}  // namespace

BenchSuite bench_tracker() {
  BenchSuite s;
  s.name = "tracker";
  s.help = "Overhead-camera tracker: ms per 640x480 frame and pose error over the field";
  s.details =
      "Renders (headless, untimed) the planar robot and the human wearing their tags over a 9x4 grid\n"
      "of the whole field, seen by a 640x480 wide-angle camera 5 m up. Times the bare ArUco detector call (the\n"
      "reference) and the whole pipeline (detect, solvePnP, tracker samples, TRACKER_POSE on memq://),\n"
      "and prints position and heading error against the ground truth. Goal: <= 10 ms per frame.";
  s.add_options = [](CLI::App& cmd) {
    cmd.add_option("--robot", g_opt.robot, "robot model wearing the tag: planar | go2")
        ->check(CLI::IsMember({"planar", "go2"}))
        ->capture_default_str();
  };
  s.register_benchmarks = register_all;
  s.summarize = summarize;
  return s;
}

}  // namespace s2c::app
