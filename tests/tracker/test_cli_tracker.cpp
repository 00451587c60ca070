// `s2c tracker` end to end: chessboard views of the simulated camera and a
// rendered frame of floor tags -> `calibrate` -> a calibration that finds the
// camera; rendered frames of both players -> `run` over the folder; printable
// markers; bad input as one line with exit code 2, leaving an existing
// calibration file untouched.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "app/tracker_scene.h"
#include "hardware/tracker/calibration.h"
#include "tests/app/cli.h"
#include "tests/tracker/fixtures.h"
#include "ui/gl_context.h"

namespace s2c::tracker {
namespace {

namespace fs = std::filesystem;
using s2c::test::lines;
using s2c::test::run;

using test::Scratch;

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(TrackerCli, CalibrateFromImagesThenRunOverAFolder) {
  ui::HeadlessGl gl;
  Scratch s;
  const Calibration truth = app::simulated_setup();
  // Chessboard views through the simulated camera's intrinsics.
  const cv::Matx33d K = camera_matrix(truth);
  fs::create_directories(s.dir / "board");
  const auto views = test::chessboard_views(K, {9, 6}, 0.03, {truth.width, truth.height});
  for (size_t i = 0; i < views.size(); ++i)
    cv::imwrite(s.path("board/view" + std::to_string(i) + ".png"), views[i]);
  // The mounted camera's frame of five floor tags.
  const std::vector<FieldTag> floor = {
      {10, -2.2, 1.2, 0}, {11, 2.2, 1.2, 0}, {12, 2.2, -1.2, 90}, {13, -2.2, -1.2, 0}, {14, 0.9, 1.3, 0}};
  game::Rules rules;
  rules.variant = "symmetric";
  {
    app::TrackerScene scene(truth, rules, sim::SimConfig{}, "planar", floor);
    scene.pose(0, 0.0, 2.5, 0);
    scene.pose(1, 1.0, 2.5, 0);
    cv::imwrite(s.path("field.png"), scene.frame());
  }
  const std::string points = s.write("points.yaml",
                                     "10: [-2.2, 1.2]\n11: [2.2, 1.2]\n12: [2.2, -1.2, 90]\n13: [-2.2, -1.2]\n"
                                     "14: [0.9, 1.3]\n15: [0, 0]\n");
  const std::string calib = s.path("calib.yaml");
  auto r = run("tracker calibrate --chessboard " + s.path("board") + " --pattern 9x6 --square 0.03 --field-image " +
               s.path("field.png") + " --field-points " + points + " --out " + calib);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("RMS reprojection error"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("field tag 15"), std::string::npos) << r.out;  // listed, not seen
  Calibration c = load_calibration(calib);
  EXPECT_NEAR(c.fx, truth.fx, 0.01 * truth.fx);
  EXPECT_LT(c.intrinsics_rms_px, 0.3);
  EXPECT_EQ(c.field_tags, 5);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c.position[size_t(k)], truth.position[size_t(k)], 0.03) << k;

  // The mounts as the scene wears them (keys of the file, edited by hand in a lab).
  c.robot = truth.robot;
  c.human = truth.human;
  save_calibration(calib, c);
  fs::create_directories(s.dir / "frames");
  {
    app::TrackerScene scene(truth, rules, sim::SimConfig{}, "planar");
    for (int i = 0; i < 4; ++i) {
      scene.pose(0, -1.8 + i, 0.5, 0.4 * i);
      scene.pose(1, 1.8 - i, -0.6, M_PI - 0.3 * i);
      cv::imwrite(s.path("frames/f" + std::to_string(i) + ".png"), scene.frame());
    }
  }
  r = run("tracker run --calib " + calib + " --source " + s.path("frames") + " --lcm memq:// --rate 40 --report 0.04");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("s2c tracker: last interval: "), std::string::npos) << r.out;  // the periodic lines
  EXPECT_NE(r.out.find("total: 4 frames"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("robot seen 100 %, human seen 100 %"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("exposure->publish latency median"), std::string::npos) << r.out;
}

TEST(TrackerCli, MarkersArePrintableImagesTheDetectorReads) {
  Scratch s;
  auto r = run("tracker marker --id 3 --id 7 --px-per-bit 20 --out " + s.path("tags"));
  ASSERT_EQ(r.code, 0) << r.out;
  for (int id : {3, 7}) {
    const cv::Mat img = cv::imread(s.path("tags/tag_4x4_50_" + std::to_string(id) + ".png"), cv::IMREAD_GRAYSCALE);
    ASSERT_EQ(img.cols, 160);  // (4 bits + border 2 + quiet zone 2) x 20 px
    const auto found = TagDetector("4x4_50").detect(img);
    ASSERT_EQ(found.size(), 1u);
    EXPECT_EQ(found[0].id, id);
  }
}

TEST(TrackerCli, BadInputIsOneLineExitTwoAndLeavesTheOldFile) {
  Scratch s;
  const std::string out = s.write("calib.yaml", "tag_size: 0.2\n");
  const std::string before = slurp(out);
  const std::string bad_calib = s.write("bad.yaml", "robot:\n  tag: 1\nhuman:\n  tag: 1\n");
  const std::string points = s.write("points.yaml", "1: [0, 0]\n2: [1, 0]\n3: [x, 1]\n");
  fs::create_directories(s.dir / "empty");
  cv::imwrite(s.path("small.png"), cv::Mat(120, 160, CV_8UC1, cv::Scalar(200)));
  const struct {
    std::string args, says;
  } cases[] = {
      {"tracker calibrate --chessboard " + s.path("empty") + " --out " + out, "holds no image"},
      {"tracker calibrate --chessboard " + s.path("small.png") + " --pattern 9by6 --out " + out, "--pattern"},
      {"tracker calibrate --chessboard " + s.path("small.png") + " --out " + out, "fewer than 3"},
      {"tracker calibrate --from " + bad_calib + " --field-points " + points + " --field-image " +
           s.path("small.png") + " --out " + out,
       "human.tag"},
      {"tracker calibrate --field-points " + points + " --field-image " + s.path("small.png") + " --out " + out,
       "3[0] = 'x'"},
      {"tracker calibrate --field-points " + s.write("ok.yaml", "1: [0, 0]\n2: [1, 0]\n3: [0, 1]\n") +
           " --field-image " + s.path("small.png") + " --out " + out,
       "160x120"},
      {"tracker calibrate --dictionary 3x3_9 --field-points " + points + " --out " + out, "--field-image"},
      {"tracker run --calib " + bad_calib + " --source " + s.path("empty") + " --lcm memq://", "human.tag"},
      {"tracker run --calib " + out + " --source " + s.path("nothing_here") + " --lcm memq://", "nothing_here"},
      {"tracker run --calib " + out + " --source " + s.path("empty") + " --lcm memq://", "holds no image"},
      {"tracker run --calib " + out + " --source " + s.path("small.png") + " --lcm memq://", "frame size"},
      {"tracker marker --id 50 --out " + s.path("tags"), "50"},
  };
  for (const auto& c : cases) {
    const auto r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    // One error line, the last (`run` announces itself before its first frame).
    const size_t err = r.out.find("s2c: error: ");
    ASSERT_NE(err, std::string::npos) << c.args << "\n" << r.out;
    EXPECT_EQ(lines(r.out.substr(err)), 1) << c.args << "\n" << r.out;
    EXPECT_EQ(r.out.find("s2c: error: ", err + 1), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(c.says, err), std::string::npos) << c.args << "\n" << r.out;
  }
  EXPECT_EQ(slurp(out), before);
}

}  // namespace
}  // namespace s2c::tracker
