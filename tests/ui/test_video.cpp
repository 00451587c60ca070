// Videos and screenshots: an MP4 read back with OpenCV has the frame count
// and size written, files appear only complete (atomic), recorded rounds (LCM
// logs) and simulated games (trajectory CSVs) render with frame timing from
// their times, and bad inputs are InputErrors naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "backend/base/error.h"
#include "backend/comm/log.h"
#include "tests/ui/ui_fixtures.h"
#include "ui/replay.h"
#include "ui/video.h"

namespace s2c::ui {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("s2c_ui_video_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string operator/(const std::string& f) const { return (path / f).string(); }
};

struct VideoInfo {
  int frames = 0, width = 0, height = 0;
  cv::Vec3b centre;  // BGR of the middle pixel of the first frame
};

// Decodes every frame (the container's count alone could be a header value).
VideoInfo read_video(const std::string& path) {
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  VideoInfo v;
  if (!cap.isOpened()) return v;
  cv::Mat f;
  while (cap.read(f)) {
    if (v.frames == 0) {
      v.width = f.cols;
      v.height = f.rows;
      v.centre = f.at<cv::Vec3b>(f.rows / 2, f.cols / 2);
    }
    ++v.frames;
  }
  return v;
}

std::vector<unsigned char> solid(int w, int h, unsigned char r, unsigned char g, unsigned char b) {
  std::vector<unsigned char> v(size_t(w) * h * 3);
  for (size_t i = 0; i < v.size(); i += 3) v[i] = r, v[i + 1] = g, v[i + 2] = b;
  return v;
}

TEST(UiVideo, RecordedVideoHasTheFramesAndSizeWritten) {
  TempDir d;
  const std::string out = d / "clip.mp4";
  {
    VideoRecorder rec(out, 320, 240, 25);
    for (int i = 0; i < 37; ++i) rec.add_gl_rgb(solid(320, 240, 200, 40, 40));
    EXPECT_FALSE(fs::exists(out)) << "nothing under the final name until close";
    rec.close();
    EXPECT_FALSE(rec.codec().empty());
  }
  VideoInfo v = read_video(out);
  EXPECT_EQ(v.frames, 37);
  EXPECT_EQ(v.width, 320);
  EXPECT_EQ(v.height, 240);
  // Colours survive (RGB in, BGR out of OpenCV): red stays red.
  EXPECT_GT(v.centre[2], 150);
  EXPECT_LT(v.centre[1], 90);
  // No temporary files left beside it.
  int files = 0;
  for (auto& e : fs::directory_iterator(d.path)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(UiVideo, DiscardedVideoLeavesNothing) {
  TempDir d;
  const std::string out = d / "gone.mp4";
  {
    VideoRecorder rec(out, 64, 64, 10);
    rec.add_gl_rgb(solid(64, 64, 0, 0, 0));
    rec.discard();
  }
  EXPECT_TRUE(fs::is_empty(d.path));
}

TEST(UiVideo, BadVideoNamesAreInputErrors) {
  TempDir d;
  EXPECT_THROW(VideoRecorder(d / "clip.avi", 64, 64, 10), InputError);
  EXPECT_THROW(VideoRecorder(d / "odd.mp4", 63, 64, 10), InputError);
  EXPECT_THROW(write_png_gl_rgb(d / "shot.jpg", solid(8, 8, 0, 0, 0), 8, 8), InputError);
}

TEST(UiVideo, ScreenshotIsAPngTopRowFirst) {
  TempDir d;
  // OpenGL order: the first row in memory is the bottom of the image.
  std::vector<unsigned char> rgb = solid(16, 8, 0, 0, 255);
  for (int c = 0; c < 16; ++c) rgb[size_t(c) * 3] = 255, rgb[size_t(c) * 3 + 2] = 0;  // bottom row red
  write_png_gl_rgb(d / "shot.png", rgb, 16, 8);
  cv::Mat img = cv::imread(d / "shot.png");
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 16);
  EXPECT_EQ(img.rows, 8);
  EXPECT_GT(img.at<cv::Vec3b>(7, 3)[2], 200) << "bottom row red";
  EXPECT_GT(img.at<cv::Vec3b>(0, 3)[0], 200) << "top row blue";
}

RenderOptions small() {
  RenderOptions o;
  o.width = 320;
  o.height = 240;
  o.ui.fps = 25;
  return o;
}

TEST(UiVideo, RecordedRoundRendersWithFrameTimingFromUtimes) {
  TempDir d;
  const std::string log = d / "round.lcmlog";
  const int64_t t0 = 1'700'000'000'000'000;
  {
    comm::LogWriter w(log);
    w.write(comm::channel::kConsoleStatus, t0, test::status());
    // 2 s of TRIAL_STATE at 50 Hz; the log's own times are off by 5 s, the
    // frames follow the messages' utime fields.
    for (int i = 0; i <= 100; ++i) {
      auto m = test::trial(-1.5f + 0.02f * i, 0.3f, 1.0f, -0.3f, i > 50 ? 1 : 0, t0 + i * 20'000);
      w.write(comm::channel::kTrialState, t0 + 5'000'000 + i * 20'000, m);
    }
    s2c_lcm::round_event_t e{};
    e.utime = t0 + 2'000'000;
    e.kind = s2c_lcm::round_event_t::FINISHED;
    e.round_id = 3;
    e.winner = "robot";
    e.cause = "touchdown";
    w.write(comm::channel::kRoundEvent, e.utime, e);
    w.close();
  }
  const std::string out = d / "round.mp4";
  int progress_calls = 0;
  RenderOptions o = small();
  o.progress = [&](int, int) { ++progress_calls; };
  RenderResult r = render_log_video(log, out, o);
  EXPECT_EQ(r.frames, 51);  // floor(2.0 s * 25) + 1
  EXPECT_EQ(progress_calls, 51);
  EXPECT_NEAR(r.duration_s, 51 / 25.0, 1e-9);
  VideoInfo v = read_video(out);
  EXPECT_EQ(v.frames, 51);
  EXPECT_EQ(v.width, 320);
  EXPECT_EQ(v.height, 240);
}

TEST(UiVideo, BadLogsAreInputErrorsNamingTheFile) {
  TempDir d;
  try {
    render_log_video(d / "missing.lcmlog", d / "x.mp4", small());
    FAIL() << "no error for a missing log";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.lcmlog"), std::string::npos) << e.what();
  }
  const std::string empty = d / "status_only.lcmlog";
  {
    comm::LogWriter w(empty);
    w.write(comm::channel::kConsoleStatus, 1, test::status());
    w.close();
  }
  try {
    render_log_video(empty, d / "x.mp4", small());
    FAIL() << "no error for a log without TRIAL_STATE";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("TRIAL_STATE"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(d / "x.mp4"));
}

// A trajectory as `s2c sim --record` writes it (planar vs planar, with the
// appended orientation and model columns), one episode ending in a touchdown.
std::string write_trajectory(const TempDir& d, int rows, bool with_models) {
  std::string path = d / "game.csv";
  std::ofstream f(path);
  f << "episode,step,t";
  for (int p = 0; p < 2; ++p)
    for (auto c : {"x", "y", "yaw", "vx", "vy", "cos_tilt", "height", "g_solo", "g_coupled", "g_total"})
      f << ",p" << p << "_" << c;
  f << ",hull_distance,a0_0,a0_1,a0_2,a1_0,a1_1,a1_2,event";
  for (int p = 0; p < 2; ++p)
    for (auto c : {"qw", "qx", "qy", "qz"}) f << ",p" << p << "_" << c;
  if (with_models) f << ",game,p0_model,p1_model";
  f << "\n";
  for (int i = 0; i < rows; ++i) {
    double t = i * 0.02, x0 = -1.4 + 0.05 * i, x1 = 1.4 - 0.01 * i;
    f << "0," << i << "," << t << "," << x0 << ",0.2,0,2.5,0,1,0.3,0.5,0.8,0.5," << x1
      << ",-0.2,3.14159,-0.5,0,1,0.3,0.5,0.8,0.5,1.0,0,0,0,0,0,0,,1,0,0,0,0,0,0,1";
    if (with_models) f << ",symmetric,planar,planar";
    f << "\n";
  }
  f << "0," << rows << "," << rows * 0.02 << std::string(22, ',') << "0,0,0,0,0,0,touchdown"
    << std::string(8, ',') << (with_models ? ",,," : "") << "\n";
  return path;
}

TEST(UiVideo, SimulatedGameRendersFromItsTrajectory) {
  TempDir d;
  const std::string csv = write_trajectory(d, 60, true);
  RenderOptions o = small();
  Trajectory tr = load_trajectory(csv, o);
  ASSERT_EQ(tr.states.size(), 61u) << "60 rows plus the finished state";
  EXPECT_EQ(tr.outcome, "touchdown");
  EXPECT_EQ(tr.spec.models[1], "planar");
  EXPECT_EQ(tr.states.back().phase, s2c_lcm::trial_state_t::PHASE_FINISHED);
  EXPECT_NEAR(tr.states[10].robot.position[0], -1.4 + 0.5, 1e-5);
  EXPECT_NEAR(tr.states[10].human.yaw, 3.14159, 1e-5);

  const std::string out = d / "game.mp4";
  RenderResult r = render_trajectory_video(csv, out, o);
  EXPECT_EQ(r.frames, 31);  // t_last = 1.20 s: floor(1.2 * 25) + 1
  VideoInfo v = read_video(out);
  EXPECT_EQ(v.frames, 31);
  EXPECT_EQ(v.width, 320);
}

TEST(UiVideo, TrajectoryErrorsNameFileAndColumn) {
  TempDir d;
  EXPECT_THROW(load_trajectory(d / "none.csv", small()), InputError);
  {
    std::ofstream f(d / "bad.csv");
    f << "episode,t,p0_x\n0,0,1\n";
  }
  try {
    load_trajectory(d / "bad.csv", small());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("p0_y"), std::string::npos) << e.what();
  }
  const std::string csv = write_trajectory(d, 5, false);
  RenderOptions o = small();
  o.episode = 7;
  try {
    load_trajectory(csv, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("episode"), std::string::npos) << e.what();
  }
  // Without model columns the options name the players.
  o.episode = -1;
  o.sim.player1 = "human";
  EXPECT_EQ(load_trajectory(csv, o).spec.models[1], "human");
}

}  // namespace
}  // namespace s2c::ui
