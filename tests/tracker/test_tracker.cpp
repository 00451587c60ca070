// The tracker's pure parts without a renderer: the calibration file (round
// trip, one-line errors), the field points file, tag poses from projected
// corners, the tracker samples (mount offset, yaw offset, a missing or
// doubled tag), the message, and the chessboard calibration on synthetic views.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "backend/base/error.h"
#include "hardware/tracker/calibrate.h"
#include "hardware/tracker/calibration.h"
#include "hardware/tracker/tracker.h"
#include "tests/tracker/fixtures.h"

namespace s2c::tracker {
namespace {

namespace fs = std::filesystem;

using test::Scratch;

// The error message of f(), or "" when it does not throw an InputError.
template <class F>
std::string input_error(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A camera 4.5 m above the field centre looking straight down, image x
// along +x (so image y along -y).
Calibration nadir() {
  Calibration c;
  c.rotation = {1, 0, 0, 0, -1, 0, 0, 0, -1};
  c.position = {0.1, -0.2, 4.5};
  return c;
}

// The detection an ideal camera would make of a tag with centre p and
// heading yaw, lying flat (face up).
Detection project(const Calibration& c, int id, cv::Vec3d p, double yaw) {
  const double h = 0.5 * c.tag_size, cy = std::cos(yaw), sy = std::sin(yaw);
  const double local[4][2] = {{-h, h}, {h, h}, {h, -h}, {-h, -h}};
  std::vector<cv::Point3d> world;
  for (const auto& l : local) world.emplace_back(p[0] + cy * l[0] - sy * l[1], p[1] + sy * l[0] + cy * l[1], p[2]);
  const cv::Matx33d Rfc = camera_rotation(c);
  const cv::Matx33d Rcf = Rfc.t();
  const cv::Vec3d t = -(Rcf * camera_position(c));
  cv::Vec3d rvec;
  cv::Rodrigues(Rcf, rvec);
  std::vector<cv::Point2d> img;
  cv::projectPoints(world, rvec, t, camera_matrix(c), c.distortion, img);
  Detection d;
  d.id = id;
  for (int k = 0; k < 4; ++k) d.corners[size_t(k)] = cv::Point2f(img[size_t(k)]);
  return d;
}

TEST(TrackerCalibration, RoundTripsThroughItsFile) {
  Scratch dir;
  Calibration c = nadir();
  c.fx = 612.5;
  c.distortion = {0.1, -0.05, 0.001, 0.002, 0.01};
  c.robot.tag = 7;
  c.robot.offset = {0.02, 0, 0.11};
  c.human.yaw_offset_deg = 90;
  const std::string path = (dir.dir / "calib.yaml").string();
  save_calibration(path, c);
  const Calibration back = load_calibration(path);
  EXPECT_DOUBLE_EQ(back.fx, 612.5);
  EXPECT_EQ(back.distortion, c.distortion);
  EXPECT_EQ(back.robot.tag, 7);
  EXPECT_EQ(back.robot.offset, c.robot.offset);
  EXPECT_DOUBLE_EQ(back.human.yaw_offset_deg, 90);
  EXPECT_EQ(back.position, c.position);
  // Written atomically: no temporary file left beside it.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(TrackerCalibration, BadValuesAreOneLineErrorsNamingFileAndKey) {
  Scratch dir;
  struct Case {
    const char* text;
    const char* key;
  } cases[] = {
      {"rotation: [1, 0, 0, 0, 1, 0, 0, 0.5, 1]\n", "rotation"},
      {"position: [0, 0]\n", "position"},
      {"distortion: [0.1, 0.2, 0.3]\n", "distortion"},
      {"dictionary: 3x3_10\n", "dictionary"},
      {"human:\n  tag: 0\n", "human.tag"},
      {"robot:\n  tag: 60\n", "robot.tag"},
      {"cx: 900\n", "cx"},
      {"fx: -3\n", "fx"},
      {"tag_siz: 0.2\n", "tag_siz"},
  };
  for (size_t i = 0; i < std::size(cases); ++i) {
    const std::string path = dir.write("bad" + std::to_string(i) + ".yaml", cases[i].text);
    const std::string e = input_error([&] { load_calibration(path); });
    EXPECT_NE(e.find(path), std::string::npos) << cases[i].text << " -> " << e;
    EXPECT_NE(e.find(cases[i].key), std::string::npos) << cases[i].text << " -> " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  // The identity rotation is a proper rotation (a camera looking up): accepted.
  EXPECT_EQ(input_error([&] {
              load_calibration(dir.write("ok.yaml", "rotation: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"));
            }),
            "");
  // A reflection is not.
  const std::string refl = dir.write("refl.yaml", "rotation: [1, 0, 0, 0, 1, 0, 0, 0, -1]\n");
  EXPECT_NE(input_error([&] { load_calibration(refl); }).find("not a rotation"), std::string::npos);
}

TEST(TrackerCalibration, FieldPointsFileAndItsErrors) {
  Scratch dir;
  const auto tags = load_field_tags(dir.write("f.yaml", "3: [-2.0, 1.0]\n4: [2, 1, 90]\n5: [0, -1.2]\n"));
  ASSERT_EQ(tags.size(), 3u);
  EXPECT_EQ(tags[1].id, 4);
  EXPECT_DOUBLE_EQ(tags[1].yaw_deg, 90);
  EXPECT_DOUBLE_EQ(tags[2].y, -1.2);
  const struct {
    const char* text;
    const char* says;
  } bad[] = {
      {"a: [1, 2]\n4: [0, 0]\n5: [1, 1]\n", "'a'"},
      {"3: [1, 2]\n3: [0, 0]\n5: [1, 1]\n", "twice"},
      {"3: [1]\n4: [0, 0]\n5: [1, 1]\n", "expected [x, y]"},
      {"3: [1, x]\n4: [0, 0]\n5: [1, 1]\n", "3[1] = 'x'"},
      {"3: [1, 2]\n4: [0, 0]\n", "at least 3"},
      {"- 1\n- 2\n", "mapping"},
  };
  for (const auto& b : bad) {
    const std::string path = dir.write("bad.yaml", b.text);
    const std::string e = input_error([&] { load_field_tags(path); });
    EXPECT_NE(e.find(path), std::string::npos) << b.text << " -> " << e;
    EXPECT_NE(e.find(b.says), std::string::npos) << b.text << " -> " << e;
  }
}

TEST(TrackerPose, RecoversATagFromItsProjectedCorners) {
  const Calibration c = nadir();
  for (double yaw : {0.0, 0.7, -2.5, 3.0}) {
    const cv::Vec3d p(1.3, -0.8, 0.39);
    const auto pose = tag_pose(project(c, 0, p, yaw), c);
    ASSERT_TRUE(pose);
    EXPECT_NEAR(pose->p[0], p[0], 1e-4);
    EXPECT_NEAR(pose->p[1], p[1], 1e-4);
    EXPECT_NEAR(pose->p[2], p[2], 1e-3);
    EXPECT_NEAR(std::remainder(heading_of(pose->R) - yaw, 2 * M_PI), 0, 1e-4);
    EXPECT_LT(pose->reproj_px, 0.01);
  }
}

TEST(TrackerPose, SamplesApplyTheMountAndMarkMissingOrDoubledTagsInvalid) {
  Calibration c = nadir();
  c.robot.offset = {0.05, 0.0, 0.09};  // tag 5 cm ahead of the trunk centre, 9 cm above it
  c.robot.yaw_offset_deg = 90;         // stuck on turned left
  const double body_yaw = 0.4;
  const double tag_yaw = body_yaw + M_PI / 2;
  const cv::Vec3d trunk(-1.0, 0.5, 0.30);
  const cv::Vec3d tag(trunk[0] + 0.05 * std::cos(body_yaw), trunk[1] + 0.05 * std::sin(body_yaw), trunk[2] + 0.09);
  const Detection seen = project(c, c.robot.tag, tag, tag_yaw);
  auto s = track({seen}, c);
  ASSERT_TRUE(s[0].valid);
  EXPECT_EQ(s[0].id, "robot");
  EXPECT_NEAR(s[0].x, trunk[0], 1e-4);
  EXPECT_NEAR(s[0].y, trunk[1], 1e-4);
  EXPECT_NEAR(s[0].z, trunk[2], 1e-3);
  EXPECT_NEAR(s[0].yaw, body_yaw, 1e-4);
  EXPECT_FALSE(s[1].valid);  // the human's tag is not in the frame
  EXPECT_EQ(s[1].id, "human");

  const auto m = to_message(s[0], 1234);
  EXPECT_EQ(m.utime, 1234);
  EXPECT_EQ(m.tracker_id, "robot");
  EXPECT_TRUE(m.valid);
  EXPECT_NEAR(2 * std::atan2(m.orientation[3], m.orientation[0]), body_yaw, 1e-5);
  const auto lost = to_message(s[1], 1234);
  EXPECT_FALSE(lost.valid);
  EXPECT_FLOAT_EQ(lost.orientation[0], 1.f);  // still a unit quaternion

  // The same tag twice (a reflection, a second print): no guess.
  s = track({seen, project(c, c.robot.tag, tag + cv::Vec3d(1, 0, 0), tag_yaw)}, c);
  EXPECT_FALSE(s[0].valid);
}

TEST(TrackerPose, AMountHeightPutsTheTagOnItsPlaneAndPublishesThatHeight) {
  Calibration c = nadir();
  c.robot.offset = {0, 0, 0.09};
  c.robot.height = 0.30;
  const cv::Vec3d trunk(2.0, 1.2, 0.30);  // far off the optical axis
  const double yaw = -1.1;
  // Corners off by a quarter pixel outward: solvePnP puts the tag nearer
  // the camera, the plane keeps it where it is.
  Detection d = project(c, c.robot.tag, trunk + cv::Vec3d(0, 0, 0.09), yaw);
  cv::Point2f centre(0, 0);
  for (const auto& p : d.corners) centre += 0.25f * p;
  for (auto& p : d.corners) p += 0.25f * (p - centre) * (1.f / float(cv::norm(p - centre)));
  auto s = track({d}, c);
  ASSERT_TRUE(s[0].valid);
  EXPECT_NEAR(s[0].x, trunk[0], 0.002);
  EXPECT_NEAR(s[0].y, trunk[1], 0.002);
  EXPECT_NEAR(s[0].yaw, yaw, 0.002);
  EXPECT_DOUBLE_EQ(s[0].z, 0.30);             // the mount's height is what is published
  EXPECT_GT(s[0].z_solved - trunk[2], 0.02);  // the tag's own solved distance is centimetres short
  // Without a height the solved pose moves the tag toward the camera,
  // sideways as well off the axis.
  c.robot.height = 0;
  s = track({d}, c);
  ASSERT_TRUE(s[0].valid);
  EXPECT_GT(std::hypot(s[0].x - trunk[0], s[0].y - trunk[1]), 0.01);
  // A wrong height shifts the point along its ray: 5 cm too high here
  // (2.3 m off the axis, 4.1 m below the camera) gives about 2.9 cm.
  c.robot.height = 0.35;
  s = track({project(c, c.robot.tag, trunk + cv::Vec3d(0, 0, 0.09), yaw)}, c);
  const double off = std::hypot(trunk[0] - c.position[0], trunk[1] - c.position[1]);
  EXPECT_NEAR(std::hypot(s[0].x - trunk[0], s[0].y - trunk[1]), 0.05 * off / (c.position[2] - 0.39), 0.002);
}

TEST(TrackerDetector, DecodesItsOwnMarkersAndRejectsUnknownDictionaries) {
  TagDetector det("4x4_50");
  EXPECT_EQ(det.cells(), 6);
  EXPECT_EQ(det.size(), 50);
  cv::Mat page(400, 600, CV_8UC1, cv::Scalar(255));
  det.marker(3, 20).copyTo(page(cv::Rect(40, 60, 160, 160)));
  det.marker(17, 20).copyTo(page(cv::Rect(350, 150, 160, 160)));
  auto found = det.detect(page);
  ASSERT_EQ(found.size(), 2u);
  std::sort(found.begin(), found.end(), [](const Detection& a, const Detection& b) { return a.id < b.id; });
  EXPECT_EQ(found[0].id, 3);
  EXPECT_EQ(found[1].id, 17);
  // Corners in printed order: top-left of the black square first (quiet zone 20 px).
  EXPECT_NEAR(found[0].corners[0].x, 40 + 20 - 0.5, 1.0);
  EXPECT_NEAR(found[0].corners[0].y, 60 + 20 - 0.5, 1.0);
  EXPECT_GT(found[0].corners[1].x, found[0].corners[0].x + 100);  // top-right to its right
  EXPECT_NE(input_error([] { TagDetector("9x9_5"); }).find("9x9_5"), std::string::npos);
  EXPECT_NE(input_error([&] { det.marker(50, 10); }).find("50"), std::string::npos);
}

// Views of a flat chessboard through a known camera (fixtures.h).
TEST(TrackerCalibrate, ChessboardIntrinsicsMatchTheCameraThatTookThem) {
  const cv::Size inner(9, 6), image(640, 480);
  const double square = 0.03, f = 520, cx = 322, cy = 236;
  const cv::Matx33d K(f, 0, cx, 0, f, cy, 0, 0, 1);
  std::vector<cv::Mat> views = test::chessboard_views(K, inner, square, image);
  std::vector<std::string> names;
  for (size_t i = 0; i < views.size(); ++i) names.push_back("view" + std::to_string(i + 1));
  views.push_back(cv::Mat(image, CV_8UC1, cv::Scalar(128)));  // no board in it
  names.push_back("blank");
  Calibration c;
  const auto rep = calibrate_intrinsics(views, names, inner, square, c);
  EXPECT_EQ(rep.views, 6);
  ASSERT_EQ(rep.rejected.size(), 1u);
  EXPECT_EQ(rep.rejected[0], "blank");
  EXPECT_LT(rep.rms_px, 0.3);
  EXPECT_DOUBLE_EQ(c.intrinsics_rms_px, rep.rms_px);
  EXPECT_NEAR(c.fx, f, 0.01 * f);
  EXPECT_NEAR(c.fy, f, 0.01 * f);
  EXPECT_NEAR(c.cx, cx, 3);
  EXPECT_NEAR(c.cy, cy, 3);
  EXPECT_EQ(c.width, 640);

  // Too few views: a one-line error naming the first image.
  const std::vector<cv::Mat> two(views.begin(), views.begin() + 2);
  const std::vector<std::string> two_names(names.begin(), names.begin() + 2);
  const std::string e = input_error([&] { calibrate_intrinsics(two, two_names, inner, square, c); });
  EXPECT_NE(e.find("view1"), std::string::npos) << e;
  EXPECT_NE(e.find("fewer than 3"), std::string::npos) << e;
}

TEST(TrackerCalibrate, FieldPoseFromTagsAtKnownPoints) {
  Calibration truth = nadir();
  // A camera on a wall bracket: tilted 15 degrees about x.
  const double a = 15 * M_PI / 180;
  const cv::Matx33d tilt(1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a));
  const cv::Matx33d R = cv::Matx33d(1, 0, 0, 0, -1, 0, 0, 0, -1) * tilt;
  truth.rotation.assign(R.val, R.val + 9);
  const std::vector<FieldTag> field = {{10, -2, 1, 0}, {11, 2, 1, 30}, {12, 2, -1, 0}, {13, -2, -1, -45}};
  std::vector<Detection> seen;
  for (const FieldTag& t : field) seen.push_back(project(truth, t.id, {t.x, t.y, 0}, t.yaw_deg * M_PI / 180));
  seen.push_back(project(truth, 40, {0, 0, 0}, 0));  // not a field tag: ignored
  Calibration c = truth;
  c.rotation = {1, 0, 0, 0, -1, 0, 0, 0, -1};
  c.position = {0, 0, 3};
  const auto rep = calibrate_field(seen, field, "frame.png", c);
  EXPECT_EQ(rep.tags, 4);
  EXPECT_TRUE(rep.missing.empty());
  EXPECT_LT(rep.rms_px, 0.01);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c.position[size_t(k)], truth.position[size_t(k)], 1e-3);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(c.rotation[size_t(k)], truth.rotation[size_t(k)], 1e-4);
  EXPECT_EQ(c.field_tags, 4);
  c.validate("calib");  // a proper rotation

  // Two tags seen of four: refused, naming the frame.
  const std::vector<Detection> few(seen.begin(), seen.begin() + 2);
  const std::string e = input_error([&] { calibrate_field(few, field, "frame.png", c); });
  EXPECT_NE(e.find("frame.png"), std::string::npos) << e;
  EXPECT_NE(e.find("at least 3"), std::string::npos) << e;
}

}  // namespace
}  // namespace s2c::tracker
