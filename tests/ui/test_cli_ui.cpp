// End to end: `s2c ui` headless and in a window under Xvfb (the screenshot
// shows the panel and the field), `s2c render` of a `s2c sim --record`
// trajectory, and the exit codes of bad input for ui / render / ctl.
#include <gtest/gtest.h>
#include <signal.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "backend/base/csv.h"
#include "backend/base/fileio.h"
#include "tests/app/cli.h"
#include "tests/tools/netns.h"

namespace s2c::test {
namespace {

namespace fs = std::filesystem;

struct Dir {
  fs::path path;
  Dir() {
    path = fs::temp_directory_path() /
           ("s2c_ui_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~Dir() { fs::remove_all(path); }
  std::string operator/(const std::string& f) const { return (path / f).string(); }
};

int count_frames(const std::string& mp4, int* w = nullptr, int* h = nullptr) {
  cv::VideoCapture cap(mp4, cv::CAP_FFMPEG);
  cv::Mat f;
  int n = 0;
  while (cap.read(f)) {
    if (w) *w = f.cols;
    if (h) *h = f.rows;
    ++n;
  }
  return n;
}

TEST(UiCli, HeadlessScreenshotAndVideo) {
  Dir d;
  test::Run r = run("ui --lcm memq:// --headless --frames 6 --width 320 --height 240 --screenshot " +
              d / "shot.png" + " --record " + d / "clip.mp4");
  ASSERT_EQ(r.code, 0) << r.out;
  cv::Mat img = cv::imread(d / "shot.png");
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 320);
  EXPECT_EQ(img.rows, 240);
  int w = 0, h = 0;
  EXPECT_EQ(count_frames(d / "clip.mp4", &w, &h), 6) << "--frames N records exactly N frames";
  EXPECT_EQ(w, 320);
  EXPECT_EQ(h, 240);
}

TEST(UiCli, BadInputExitsTwoWithOneLine) {
  Dir d;
  const std::vector<std::string> cases = {
       std::string("ui --lcm memq:// --headless --frames 1 --width 3"),
        "ui --lcm memq:// --headless --frames 1 --record " + d / "x.avi",
        "ui --lcm memq:// --headless --frames 1 --key " + d / "missing.key",
        "ui --lcm bogus:// --headless --frames 1",
        "ui --lcm memq:// --headless --frames 1 --skin " + d / "nope.obj",
        "render --log " + d / "missing.lcmlog" + " --out " + d / "x.mp4",
        "render --trajectory " + d / "missing.csv" + " --out " + d / "x.mp4",
        "render --out " + d / "x.mp4", "ctl arm --lcm memq://", "ctl fly --lcm memq://"};
  for (const std::string& args : cases) {
    test::Run r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_EQ(lines(r.out), 1) << args << "\n" << r.out;
  }
  test::Run r = run("render --log " + d / "missing.lcmlog" + " --out " + d / "x.mp4");
  EXPECT_NE(r.out.find("missing.lcmlog"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "x.mp4"));
}

TEST(UiCli, CtlWithoutConsoleExitsOne) {
  test::Run r = run("ctl start --lcm memq:// --timeout 0.2");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("no CONSOLE_STATUS"), std::string::npos) << r.out;
}

TEST(UiCli, RendersASimulatedGo2Game) {
  Dir d;
  test::Run sim = run("sim --robot go2 --episodes 1 --seed 3 --record " + d / "game.csv");
  ASSERT_EQ(sim.code, 0) << sim.out;
  auto rows = csv_parse(read_file(d / "game.csv"));
  ASSERT_GT(rows.size(), 2u);
  // The appended columns: orientation, go2 joint angles, game and models.
  const auto& hdr = rows[0];
  auto col = [&](const std::string& c) { return std::find(hdr.begin(), hdr.end(), c) - hdr.begin(); };
  ASSERT_LT(size_t(col("p0_j11")), hdr.size());
  ASSERT_LT(size_t(col("p0_model")), hdr.size());
  EXPECT_EQ(rows[1][size_t(col("p0_model"))], "go2");
  EXPECT_LT(size_t(col("event")), size_t(col("p0_qw"))) << "new columns only appended";
  double t_last = 0;
  for (size_t i = 1; i < rows.size(); ++i)
    if (rows[i].size() > 2 && !rows[i][2].empty()) t_last = std::stod(rows[i][2]);

  test::Run r = run("render --trajectory " + d / "game.csv" + " --out " + d / "game.mp4" +
              " --width 320 --height 240 --fps 10");
  ASSERT_EQ(r.code, 0) << r.out;
  int w = 0;
  EXPECT_EQ(count_frames(d / "game.mp4", &w), int(std::floor(t_last * 10 + 1e-6)) + 1) << r.out;
  EXPECT_EQ(w, 320);
}

TEST(UiCli, WindowUnderXvfbShowsThePanelAndTheField) {
  ASSERT_EQ(std::system("command -v xvfb-run >/dev/null 2>&1"), 0)
      << "xvfb-run is missing: scripts/install-deps.sh installs it (package xvfb)";
  Dir d;
  const int W = 1100, H = 700;
  // Under `make asan`, the windowed process's GLX/DRI driver (dlopened and
  // closed by Mesa, so LeakSanitizer cannot even name it) keeps 112 bytes to
  // the end: leak checking is off for this one process only. The headless
  // paths (EGL) stay leak-checked in the tests above.
  test::Run r = run("ui --lcm memq:// --frames 8 --width " + std::to_string(W) + " --height " +
                  std::to_string(H) + " --screenshot " + d / "window.png",
              "xvfb-run -a -s '-screen 0 1280x800x24' env ASAN_OPTIONS=detect_leaks=0");
  ASSERT_EQ(r.code, 0) << r.out;
  cv::Mat img = cv::imread(d / "window.png");
  ASSERT_FALSE(img.empty()) << r.out;
  ASSERT_EQ(img.cols, W);
  ASSERT_EQ(img.rows, H);
  // The panel is the right third or less (240..380 px): ImGui's dark window
  // with the big red e-stop near its top.
  const int panel_x = W - std::min(380, std::max(240, W / 3));
  int dark = 0, red = 0, panel = 0;
  for (int y = 0; y < H; ++y)
    for (int x = panel_x + 4; x < W; ++x, ++panel) {
      cv::Vec3b p = img.at<cv::Vec3b>(y, x);  // BGR
      dark += p[0] < 50 && p[1] < 50 && p[2] < 50;
      red += p[2] > 160 && p[1] < 60 && p[0] < 60 && y < H / 4;
    }
  EXPECT_GT(dark, panel / 2) << "panel background";
  EXPECT_GT(red, 5000) << "the e-stop button";
  // The field: turf green over much of the left part.
  int green = 0, field = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < panel_x; ++x, ++field) {
      cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      green += p[1] > p[2] + 15 && p[1] > p[0] + 15;
    }
  EXPECT_GT(green, field / 4) << "turf";
}

// The real thing over udpm:// inside tests/tools/lcm-netns (label `lcm`): the
// console with its twin, the UI headless and s2c ctl as three processes.
TEST(UiLive, ConsoleUiAndCtlOverUdpm) {
  S2C_REQUIRE_LOOPBACK_ONLY();
  Dir d;
  const std::string url = std::string("'") + test::kUdpmUrl + "'";
  const std::string exe = S2C_EXE;
  // Background processes; their pids go to files so the test ends exactly them.
  auto spawn = [&](const std::string& args, const std::string& name) {
    std::string cmd = "(" + exe + " " + args + " > " + d / (name + ".log") + " 2>&1 & echo $! > " +
                      d / (name + ".pid") + ")";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
  };
  auto pid_of = [&](const std::string& name) { return std::stoi(read_file(d / (name + ".pid"))); };
  spawn("console --twin --lcm " + url + " --store " + d / "trials.db" + " --duration 30", "console");
  spawn("ui --headless --lcm " + url + " --duration 10 --width 320 --height 240 --screenshot " +
            d / "live.png",
        "ui");
  // ARM needs fresh ROBOT_STATE from the twin, which starts with the console:
  // retry while the console refuses.
  test::Run arm;
  for (int i = 0; i < 10; ++i) {
    arm = run("ctl arm --lcm " + url + " --role player0 --method stand --timeout 10");
    if (arm.code != 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  EXPECT_EQ(arm.code, 0) << arm.out << read_file(d / "console.log");
  EXPECT_NE(arm.out.find("ARMED"), std::string::npos) << arm.out;
  test::Run start = run("ctl start --lcm " + url + " --timeout 10");
  EXPECT_EQ(start.code, 0) << start.out;
  EXPECT_NE(start.out.find("STARTED"), std::string::npos) << start.out;
  test::Run bad = run("ctl arm --lcm " + url + " --role attacker --method stand --timeout 10");
  EXPECT_EQ(bad.code, 2) << "symmetric game: no attacker role\n" << bad.out;

  // The UI ends by itself after 10 s; then stop the console.
  const int ui_pid = pid_of("ui");
  for (int i = 0; i < 200 && ::kill(ui_pid, 0) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ::kill(pid_of("console"), SIGTERM);
  const std::string ui_log = read_file(d / "ui.log");
  long states = 0;
  if (auto p = ui_log.find("frames, "); p != std::string::npos) states = std::stol(ui_log.substr(p + 8));
  EXPECT_GT(states, 100) << ui_log;
  cv::Mat img = cv::imread(d / "live.png");
  ASSERT_FALSE(img.empty()) << ui_log;
  EXPECT_EQ(img.cols, 320);
  for (int i = 0; i < 100 && ::kill(pid_of("console"), 0) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
}

}  // namespace
}  // namespace s2c::test
