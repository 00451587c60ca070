// A whole round with the overhead-camera tracker in the loop: console and
// twin in-process on memq:// (tests/console's rig), the twin's own exact
// TRACKER_POSE switched off (every sample dropped), and a camera thread that
// draws the twin's players as they are now (app::TrackerScene, tags on the
// robot's hull and the human's head plate) and puts each frame through
// `s2c tracker run`'s runner onto the same bus.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <thread>

#include "app/tracker_scene.h"
#include "hardware/tracker/runner.h"
#include "tests/console/console_fixtures.h"
#include "tests/tracker/fixtures.h"
#include "ui/gl_context.h"

namespace s2c::console::testing {
namespace {

using s2c_lcm::round_event_t;

// Console + twin on memq:// with the twin's exact poses off, and a camera
// thread rendering the twin's players through the tracker onto the bus.
struct CameraRig {
  app::Config c = quick_config();
  std::unique_ptr<Live> live;
  tracker::Calibration cam;
  std::atomic<bool> stop{false}, cover_robot{false};
  std::atomic<int64_t> frames{0}, robot_seen{0}, human_seen{0};
  std::atomic<double> worst_xy{0}, rate_hz{0};
  std::string error;
  std::thread camera;

  CameraRig() {
    c.twin.tracker_dropout = 1.0;  // the twin publishes no exact poses
    // A human who keeps to the boundary: one who runs into the robot stands
    // over its tag (the camera's view of a contact).
    c.twin.human_strategy = "hug";
    // The camera is software-rendered beside the console and the twin (about
    // 15 frames a second on 2 shared cores, where a real one gives 30 or
    // more): the watchdog gets room for that rate and a late frame or two.
    c.console.watchdog_ms = 500;
    live = std::make_unique<Live>(c);
    // Above the asymmetric field's centre.
    const double cx = c.game.center_x();
    cam = app::overhead_calibration({cx + 0.05, -0.2, 5.0}, {cx, 0, 0}, 380, 640, 480);
    cam.robot.offset = {0, 0, 0.092};
    cam.robot.height = 0.30;
    cam.human.offset = {0, 0, 0.92};
    cam.human.height = 0.90;
    camera = std::thread([this] { run(); });
  }
  ~CameraRig() { finish(); }
  void finish() {
    stop.store(true);
    if (camera.joinable()) camera.join();
    live->shutdown();
  }

  void run() {
    try {
      ui::HeadlessGl gl;
      app::TrackerScene scene(cam, c.game, c.sim, c.console.robot, {}, 1);
      tracker::TrackerRunner runner(cam, live->bus);
      while (!stop.load()) {
        const game::PlayerState r = live->twin->robot_truth(), h = live->twin->human_truth();
        const int64_t exposure = tracker::wall_us();
        scene.pose(0, r.pos.x, r.pos.y, r.yaw);
        scene.pose(1, h.pos.x, h.pos.y, h.yaw);
        cv::Mat frame = scene.frame();
        if (cover_robot.load())  // a hand over the robot's tag
          cv::circle(frame, tracker::test::pixel_of(cam, {r.pos.x, r.pos.y, cam.robot.height + cam.robot.offset[2]}), 25, cv::Scalar(90, 80, 70),
                     cv::FILLED);
        const auto s = runner.process(frame, exposure);
        ++frames;
        robot_seen += s[0].valid;
        human_seen += s[1].valid;
        rate_hz = runner.total().rate_hz;
        for (int k = 0; k < 2; ++k) {
          const game::PlayerState& t = k == 0 ? r : h;
          if (s[size_t(k)].valid)
            worst_xy = std::max(worst_xy.load(), std::hypot(s[size_t(k)].x - t.pos.x, s[size_t(k)].y - t.pos.y));
        }
      }
    } catch (const std::exception& e) {
      error = e.what();
    }
  }

  // Waits for the round's FINISHED or ABORTED.
  std::optional<Recorder::Event> outcome(double timeout_s = 30) {
    std::optional<Recorder::Event> out;
    wait_until([&] {
      for (const auto& e : live->ui->events())
        if (e.ev.kind == round_event_t::FINISHED || e.ev.kind == round_event_t::ABORTED) out = e;
      return out.has_value();
    }, timeout_s);
    return out;
  }
  std::string summary() const {
    char b[200];
    std::snprintf(b, sizeof b, "camera: %lld frames at %.1f Hz, robot seen %lld, human seen %lld, worst xy %.3f m",
                  (long long)frames.load(), rate_hz.load(), (long long)robot_seen.load(),
                  (long long)human_seen.load(), worst_xy.load());
    return b;
  }
};

TEST(TrackerLive, ARoundRunsOnCameraTrackingFromArmToFinish) {
  CameraRig rig;
  auto& ui = *rig.live->ui;
  ASSERT_TRUE(ui.wait_status());
  ASSERT_TRUE(wait_until([&] { return rig.frames.load() > 10; })) << rig.error;
  ui.arm("attacker", "goal");
  auto armed = ui.wait_event(round_event_t::ARMED);
  ASSERT_TRUE(armed) << rig.live->console->counters().last_rejection;
  ui.start();
  ASSERT_TRUE(ui.wait_event(round_event_t::STARTED)) << ui.event_log();
  const auto end = rig.outcome();
  rig.finish();
  std::printf("%s\n", rig.summary().c_str());
  ASSERT_TRUE(end) << "no outcome: " << ui.event_log();
  ASSERT_EQ(end->ev.kind, round_event_t::FINISHED) << ui.event_log();
  EXPECT_TRUE(rig.error.empty()) << rig.error;
  EXPECT_FALSE(end->ev.cause.empty());
  EXPECT_GT(ui.running_states(), 10);
  // Every pose came from the camera: the twin sent none.
  EXPECT_EQ(rig.live->twin->stats().tracker_poses, 0);
  EXPECT_GT(rig.frames.load(), 30);
  EXPECT_GE(rig.robot_seen.load(), rig.frames.load() * 9 / 10);
  EXPECT_GE(rig.human_seen.load(), rig.frames.load() * 9 / 10);
  // Unsupersampled frames of players in motion (each drawn from the truth
  // read just before it): within a few centimetres.
  EXPECT_LT(rig.worst_xy.load(), 0.05);
  auto row = rig.live->store->round(end->ev.round_id);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->state, trial::RoundState::finished);
  EXPECT_TRUE(row->hps.has_value());  // the human's speed, measured from camera samples
}

TEST(TrackerLive, AHandOverTheRobotsTagLetsTheWatchdogAbortTheRound) {
  CameraRig rig;
  auto& ui = *rig.live->ui;
  ASSERT_TRUE(ui.wait_status());
  ASSERT_TRUE(wait_until([&] { return rig.frames.load() > 10; })) << rig.error;
  ui.arm("attacker", "goal");
  ASSERT_TRUE(ui.wait_event(round_event_t::ARMED)) << rig.live->console->counters().last_rejection;
  ui.start();
  ASSERT_TRUE(ui.wait_event(round_event_t::STARTED)) << ui.event_log();
  rig.cover_robot.store(true);
  const auto end = rig.outcome();
  rig.finish();
  std::printf("%s\n", rig.summary().c_str());
  ASSERT_TRUE(end) << "no outcome: " << ui.event_log();
  EXPECT_EQ(end->ev.kind, round_event_t::ABORTED) << ui.event_log();
  EXPECT_NE(end->ev.reason.find("watchdog: TRACKER_POSE 'robot'"), std::string::npos) << end->ev.reason;
  EXPECT_LT(rig.robot_seen.load(), rig.frames.load());
  // The robot is damped at once.
  EXPECT_TRUE(wait_until([&] {
    for (const auto& cmd : ui.cmds())
      if (cmd.cmd.mode == s2c_lcm::robot_cmd_t::MODE_DAMPING) return true;
    return false;
  }, 2));
}

}  // namespace
}  // namespace s2c::console::testing
