// The tracker against rendered frames (EGL, ui::CameraView): tags drawn as
// MuJoCo textures on the planar robot's trunk and on the human's head plate,
// seen by a 640x480 wide-angle camera 5 m up (app::simulated_setup; the
// tags 16-30 pixels across); the field frame calibrated
// from floor tags in a rendered frame, then poses across the field compared
// with the scene's ground truth; an occluded tag; and `run` over a folder of
// frames publishing TRACKER_POSE on memq://.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "app/tracker_scene.h"
#include "backend/base/error.h"
#include "backend/comm/bus.h"
#include "hardware/tracker/calibrate.h"
#include "hardware/tracker/runner.h"
#include "tests/tracker/fixtures.h"
#include "ui/gl_context.h"

namespace s2c::tracker {
namespace {

namespace fs = std::filesystem;

ui::HeadlessGl& gl() {
  static ui::HeadlessGl ctx;
  ctx.make_current();
  return ctx;
}

Calibration truth() { return app::simulated_setup(); }

const std::vector<FieldTag> kFloor = {
    {10, -2.2, 1.2, 0}, {11, 2.2, 1.2, 0}, {12, 2.2, -1.2, 90}, {13, -2.2, -1.2, 0}, {14, 0.9, 1.3, 0}};

game::Rules rules() {
  game::Rules r;
  r.variant = "symmetric";
  return r;
}

struct Errors {
  double pos = 0, heading_deg = 0, z = 0;
};

Errors errors(const TrackerSample& s, const std::array<double, 4>& t) {
  Errors e;
  e.pos = std::hypot(s.x - t[0], s.y - t[1]);
  e.z = std::fabs(s.z - t[2]);
  e.heading_deg = std::fabs(std::remainder(s.yaw - t[3], 2 * M_PI)) * 180 / M_PI;
  return e;
}

TEST(TrackerRender, FieldCalibrationFromRenderedFloorTagsFindsTheCamera) {
  gl();
  const Calibration t = truth();
  app::TrackerScene scene(t, rules(), sim::SimConfig{}, "planar", kFloor);
  scene.pose(0, 0.0, 2.5, 0);  // players off the floor tags' way
  scene.pose(1, 1.0, 2.5, 0);
  const cv::Mat frame = scene.frame();
  TagDetector det(t.dictionary);
  Calibration c = t;
  c.rotation = {1, 0, 0, 0, -1, 0, 0, 0, -1};
  c.position = {0, 0, 3};
  const auto rep = calibrate_field(det.detect(frame), kFloor, "frame", c);
  EXPECT_EQ(rep.tags, 5);
  // 16-pixel floor tags: corners to about half a pixel, the camera to millimetres.
  EXPECT_LT(rep.rms_px, 1.0);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c.position[size_t(k)], t.position[size_t(k)], 0.01) << k;
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(c.rotation[size_t(k)], t.rotation[size_t(k)], 0.005) << k;
}

TEST(TrackerRender, PosesAcrossTheFieldWithinTwoCentimetresAndTwoDegrees) {
  gl();
  const Calibration t = truth();
  // The tracker uses the camera pose the field calibration found, as it would live.
  app::TrackerScene floor(t, rules(), sim::SimConfig{}, "planar", kFloor);
  floor.pose(0, 0.0, 2.5, 0);
  floor.pose(1, 1.0, 2.5, 0);
  TagDetector det(t.dictionary);
  Calibration c = t;
  calibrate_field(det.detect(floor.frame()), kFloor, "frame", c);

  app::TrackerScene scene(t, rules(), sim::SimConfig{}, "planar");
  const struct {
    double rx, ry, ryaw, hx, hy, hyaw;
  } poses[] = {
      {-2.3, 1.3, 0.0, 2.3, -1.3, M_PI},    // opposite corners
      {-1.4, 0.0, 0.5, 1.4, 0.0, -2.8},     // the spawns, turned
      {0.0, -1.2, -1.6, 0.4, 1.2, 1.6},     // near the side lines
      {2.2, 1.0, 2.9, -2.2, -1.0, -0.3},    // the far corners
      {0.5, 0.3, -0.9, -0.6, -0.4, 0.9},    // close together in the middle
  };
  for (const auto& p : poses) {
    scene.pose(0, p.rx, p.ry, p.ryaw);
    scene.pose(1, p.hx, p.hy, p.hyaw);
    const auto s = track(det.detect(scene.frame()), c);
    for (int k = 0; k < 2; ++k) {
      SCOPED_TRACE(std::string(k == 0 ? "robot" : "human") + " at " + std::to_string(k == 0 ? p.rx : p.hx) +
                   ", " + std::to_string(k == 0 ? p.ry : p.hy));
      ASSERT_TRUE(s[size_t(k)].valid);
      const Errors e = errors(s[size_t(k)], scene.truth(k));
      EXPECT_LE(e.pos, 0.02);
      EXPECT_LE(e.heading_deg, 2.0);
      EXPECT_LE(e.z, 0.05);
    }
  }
}

TEST(TrackerRender, TheGo2WearsItsTagOnAPlateOnTheTrunk) {
  gl();
  Calibration t = truth();
  t.robot.offset = {0, 0, 0.059};  // the go2's trunk box is 0.114 m tall: a plate 2 mm above it
  app::TrackerScene scene(t, rules(), sim::SimConfig{}, "go2");
  t.robot.height = scene.truth(0)[2];  // its trunk centre as the scene stands it
  TagDetector det(t.dictionary);
  for (const auto& p : {std::array<double, 3>{-1.9, 0.9, 0.4}, std::array<double, 3>{1.6, -1.1, -2.6}}) {
    scene.pose(0, p[0], p[1], p[2]);
    scene.pose(1, -p[0], -p[1], 0);
    const auto s = track(det.detect(scene.frame()), t);
    ASSERT_TRUE(s[0].valid) << p[0] << ", " << p[1];
    const Errors e = errors(s[0], scene.truth(0));
    EXPECT_LE(e.pos, 0.02);
    EXPECT_LE(e.heading_deg, 2.0);
  }
}

TEST(TrackerRender, AnOccludedTagIsInvalidAndTheOtherStillTracked) {
  gl();
  const Calibration t = truth();
  app::TrackerScene scene(t, rules(), sim::SimConfig{}, "planar");
  scene.pose(0, -0.8, 0.4, 0.3);
  scene.pose(1, 1.2, -0.5, 2.0);
  cv::Mat frame = scene.frame();
  TagDetector det(t.dictionary);
  ASSERT_TRUE(track(det.detect(frame), t)[0].valid);
  // A hand over the robot's tag: cover where its centre projects.
  const auto r = scene.truth(0);
  const cv::Point centre = test::pixel_of(t, {r[0], r[1], r[2] + t.robot.offset[2]});
  cv::Mat half = frame.clone();
  cv::rectangle(half, cv::Rect(centre.x - 20, centre.y - 20, 20, 40), cv::Scalar(90, 80, 70), cv::FILLED);
  cv::circle(frame, centre, 20, cv::Scalar(90, 80, 70), cv::FILLED);
  for (const cv::Mat& f : {frame, half}) {
    const auto s = track(det.detect(f), t);
    EXPECT_FALSE(s[0].valid);
    EXPECT_TRUE(s[1].valid);
    EXPECT_LE(errors(s[1], scene.truth(1)).pos, 0.02);
  }
}

TEST(TrackerRender, RunOverAFolderPublishesBothTrackersPerFrameAtExposureTime) {
  gl();
  const Calibration t = truth();
  app::TrackerScene scene(t, rules(), sim::SimConfig{}, "planar");
  const fs::path dir = fs::temp_directory_path() / ("s2c_tracker_run_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int n = 6;
  for (int i = 0; i < n; ++i) {
    scene.pose(0, -1.5 + 0.5 * i, 0.2, 0.1 * i);
    scene.pose(1, 1.5 - 0.4 * i, -0.3, M_PI);
    cv::Mat f = scene.frame();
    if (i == 3) cv::rectangle(f, cv::Rect(0, 0, 640, 480), cv::Scalar(60, 60, 60), cv::FILLED);  // lens covered
    char name[32];
    std::snprintf(name, sizeof name, "frame_%03d.png", i);
    cv::imwrite((dir / name).string(), f);
  }
  comm::Bus bus("memq://");
  std::vector<s2c_lcm::tracker_pose_t> got;
  std::vector<int64_t> arrival;
  bus.subscribe<s2c_lcm::tracker_pose_t>(comm::channel::kTrackerPose,
                                         [&](const s2c_lcm::tracker_pose_t& m, const comm::MessageInfo&) {
                                           got.push_back(m);
                                           arrival.push_back(wall_us());
                                         });
  FrameSource src(dir.string(), t.width, t.height, 50);
  EXPECT_FALSE(src.camera());
  EXPECT_DOUBLE_EQ(src.rate_hz(), 50);
  TrackerRunner runner(t, bus);
  std::atomic<bool> stop{false};
  const int64_t t0 = wall_us();
  const LatencySummary sum = runner.run(src, stop);
  bus.drain();
  fs::remove_all(dir);
  EXPECT_EQ(sum.frames, n);
  EXPECT_EQ(sum.valid[0], n - 1);
  EXPECT_EQ(sum.valid[1], n - 1);
  EXPECT_GT(sum.median_ms, 0);
  EXPECT_LE(sum.median_ms, sum.max_ms);
  ASSERT_EQ(got.size(), size_t(2 * n));
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].tracker_id, i % 2 == 0 ? "robot" : "human");
    EXPECT_EQ(got[i].valid, i / 2 != 3) << i;
    EXPECT_GE(got[i].utime, t0);
    EXPECT_LE(got[i].utime, arrival[i]);  // stamped at exposure, not in the future
    if (i % 2 == 1) {
      EXPECT_EQ(got[i].utime, got[i - 1].utime);  // one exposure, two trackers
    }
  }
  // Paced at 50 Hz: frame k's turn comes k x 20 ms after the first's, never
  // sooner (later only when the machine cannot keep up).
  for (int k = 1; k < n; ++k) EXPECT_GE(got[size_t(2 * k)].utime - got[0].utime, k * 20'000 - 1'000) << k;
  // The same frames as a video file (lossless FFV1): played at its own rate.
  const std::string video = (fs::temp_directory_path() / ("s2c_tracker_run_" + std::to_string(::getpid()) + ".mkv")).string();
  {
    cv::VideoWriter w(video, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 25, cv::Size(t.width, t.height));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < n; ++i) {
      scene.pose(0, -1.5 + 0.5 * i, 0.2, 0.1 * i);
      scene.pose(1, 1.5 - 0.4 * i, -0.3, M_PI);
      w.write(scene.frame());
    }
  }
  FrameSource vid(video, t.width, t.height);
  EXPECT_DOUBLE_EQ(vid.rate_hz(), 25);
  const LatencySummary vs = TrackerRunner(t, bus).run(vid, stop);
  fs::remove(video);
  EXPECT_EQ(vs.frames, n);
  EXPECT_EQ(vs.valid[0], n);
  EXPECT_EQ(vs.valid[1], n);
  // Frames of another size than the calibration's are bad input.
  EXPECT_THROW(runner.process(cv::Mat(240, 320, CV_8UC3, cv::Scalar(0)), wall_us()), InputError);
}

}  // namespace
}  // namespace s2c::tracker
