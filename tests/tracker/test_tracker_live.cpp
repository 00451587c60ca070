// A whole round with the overhead-camera tracker in the loop: console and
// twin in-process on memq:// (tests/console's rig), the twin's own exact
// TRACKER_POSE switched off (every sample dropped), and a camera thread that
// draws the twin's players as they are now (app::TrackerScene, tags on the
// robot's hull and the human's head plate) and puts each frame through
// `s2c tracker run`'s runner onto the same bus.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "app/tracker_scene.h"
#include "hardware/tracker/runner.h"
#include "tests/console/console_fixtures.h"
#include "ui/gl_context.h"

namespace s2c::console::testing {
namespace {

using s2c_lcm::round_event_t;

TEST(TrackerLive, ARoundRunsOnCameraTrackingFromArmToFinish) {
  auto c = quick_config();
  c.twin.tracker_dropout = 1.0;  // the twin publishes no exact poses
  // A human who keeps to the boundary: one who runs into the robot stands
  // over its tag (the camera's view of a contact), and the round ends by the
  // watchdog (AnOccludedTagIsInvalidAndTheOtherStillTracked covers that).
  c.twin.human_strategy = "hug";
  // The camera is software-rendered beside the console and the twin (about
  // 17 frames a second on 2 shared cores, where a real one gives 30 or more):
  // the watchdog gets room for that rate and a missed frame or two.
  c.console.watchdog_ms = 500;
  Live live(c);
  auto& ui = *live.ui;

  // The camera above the asymmetric field's centre.
  const double cx = c.game.center_x();
  tracker::Calibration cam = app::overhead_calibration({cx + 0.05, -0.2, 5.0}, {cx, 0, 0}, 380, 640, 480);
  cam.robot.offset = {0, 0, 0.092};
  cam.robot.height = 0.30;
  cam.human.offset = {0, 0, 0.92};
  cam.human.height = 0.90;

  std::atomic<bool> stop{false};
  std::atomic<int64_t> frames{0}, robot_seen{0}, human_seen{0};
  std::atomic<double> worst_xy{0};
  std::string camera_error;
  std::atomic<double> runner_total{0};
  std::thread camera([&] {
    try {
      ui::HeadlessGl gl;
      app::TrackerScene scene(cam, c.game, c.sim, c.console.robot, {}, 1);
      tracker::TrackerRunner runner(cam, live.bus);
      while (!stop.load()) {
        const game::PlayerState r = live.twin->robot_truth(), h = live.twin->human_truth();
        const int64_t exposure = tracker::wall_us();
        scene.pose(0, r.pos.x, r.pos.y, r.yaw);
        scene.pose(1, h.pos.x, h.pos.y, h.yaw);
        const auto s = runner.process(scene.frame(), exposure);
        runner_total = runner.total().rate_hz;
        ++frames;
        robot_seen += s[0].valid;
        human_seen += s[1].valid;
        for (int k = 0; k < 2; ++k) {
          const game::PlayerState& t = k == 0 ? r : h;
          if (s[size_t(k)].valid)
            worst_xy = std::max(worst_xy.load(), std::hypot(s[size_t(k)].x - t.pos.x, s[size_t(k)].y - t.pos.y));
        }
      }
    } catch (const std::exception& e) {
      camera_error = e.what();
    }
  });

  ASSERT_TRUE(ui.wait_status());
  ASSERT_TRUE(wait_until([&] { return frames.load() > 10; })) << camera_error;
  ui.arm("attacker", "goal");
  auto armed = ui.wait_event(round_event_t::ARMED);
  ASSERT_TRUE(armed) << live.console->counters().last_rejection;
  ui.start();
  ASSERT_TRUE(ui.wait_event(round_event_t::STARTED)) << ui.event_log();
  ASSERT_TRUE(wait_until([&] {
    for (const auto& e : ui.events())
      if (e.ev.kind == round_event_t::FINISHED || e.ev.kind == round_event_t::ABORTED) return true;
    return false;
  }, 30));
  auto fin = ui.wait_event(round_event_t::FINISHED, 0.1);
  const auto lat = runner_total.load();
  stop.store(true);
  camera.join();
  live.shutdown();
  std::printf("camera: %lld frames at %.1f Hz, robot seen %lld, human seen %lld, worst xy %.3f m; %s\n",
              (long long)frames.load(), lat, (long long)robot_seen.load(), (long long)human_seen.load(),
              worst_xy.load(), fin ? ("finished: " + fin->ev.winner + " by " + fin->ev.cause).c_str() : "no outcome");
  ASSERT_TRUE(fin) << "no outcome: " << ui.event_log() << live.console->counters().last_rejection;
  EXPECT_TRUE(camera_error.empty()) << camera_error;
  EXPECT_FALSE(fin->ev.cause.empty());
  EXPECT_GT(ui.running_states(), 10);
  // Every pose came from the camera: the twin sent none.
  EXPECT_EQ(live.twin->stats().tracker_poses, 0);
  EXPECT_GT(frames.load(), 30);
  EXPECT_GE(robot_seen.load(), frames.load() * 9 / 10);
  EXPECT_GE(human_seen.load(), frames.load() * 9 / 10);
  // Unsupersampled frames of players in motion (a frame is drawn from the
  // truth read just before it): within a few centimetres.
  EXPECT_LT(worst_xy.load(), 0.05);
  auto row = live.store->round(fin->ev.round_id);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->state, trial::RoundState::finished);
  EXPECT_TRUE(row->hps.has_value());  // the human's speed, measured from camera samples
}

}  // namespace
}  // namespace s2c::console::testing
