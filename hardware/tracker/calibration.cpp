#include "hardware/tracker/calibration.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <sstream>

#include "backend/base/error.h"
#include "backend/base/fileio.h"

namespace s2c::tracker {
namespace {

struct DictionaryName {
  const char* name;
  int size;
};
// OpenCV's predefined dictionaries, in the order of cv::aruco::PREDEFINED_DICTIONARY_NAME.
constexpr DictionaryName kDictionaries[] = {
    {"4x4_50", 50},        {"4x4_100", 100},      {"4x4_250", 250},        {"4x4_1000", 1000},
    {"5x5_50", 50},        {"5x5_100", 100},      {"5x5_250", 250},        {"5x5_1000", 1000},
    {"6x6_50", 50},        {"6x6_100", 100},      {"6x6_250", 250},        {"6x6_1000", 1000},
    {"7x7_50", 50},        {"7x7_100", 100},      {"7x7_250", 250},        {"7x7_1000", 1000},
    {"aruco_original", 1024}, {"apriltag_16h5", 30}, {"apriltag_25h9", 35}, {"apriltag_36h10", 2320},
    {"apriltag_36h11", 587},
};

std::string num(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

std::string list_text(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

void check_mount(const TagMount& m, const std::string& where, const std::string& key, int dict) {
  if (m.id.empty()) throw_input(where, key + ".id", m.id, "expected a tracker id");
  if (m.offset.size() != 3)
    throw_input(where, key + ".offset", list_text(m.offset), "expected [x, y, z] (3 values)");
  if (m.tag >= dict)
    throw_input(where, key + ".tag", std::to_string(m.tag),
                "not in the dictionary (ids 0.." + std::to_string(dict - 1) + ")");
}

}  // namespace

std::vector<std::string> dictionary_names() {
  std::vector<std::string> v;
  for (const auto& d : kDictionaries) v.push_back(d.name);
  return v;
}

int dictionary_size(const std::string& name, const std::string& where, const std::string& key) {
  for (const auto& d : kDictionaries)
    if (name == d.name) return d.size;
  std::string all;
  for (const auto& d : kDictionaries) all += (all.empty() ? "" : " | ") + std::string(d.name);
  throw_input(where, key, name, "expected one of: " + all);
}

void Calibration::visit(config::Visitor& v) {
  v.value("dictionary", dictionary, dictionary_names(),
          "fiducial family: an ArUco dictionary (OpenCV's predefined ones, AprilTag families included)");
  v.value("tag_size", tag_size, 0.01, 2, "edge of the printed black square (m)");
  v.value("width", width, 16, 16384, "image width the intrinsics belong to (px)");
  v.value("height", height, 16, 16384, "image height the intrinsics belong to (px)");
  v.value("fx", fx, 1, 1e6, "focal length x (px)");
  v.value("fy", fy, 1, 1e6, "focal length y (px)");
  v.value("cx", cx, -1e5, 1e5, "principal point x (px, OpenCV: pixel centres at integers)");
  v.value("cy", cy, -1e5, 1e5, "principal point y (px)");
  v.value("distortion", distortion, -1e4, 1e4, "distortion coefficients, OpenCV order k1 k2 p1 p2 [k3 ...]");
  v.value("intrinsics_rms_px", intrinsics_rms_px, -1, 1e4,
          "calibrateCamera's RMS reprojection error over the chessboard images (px; -1: not measured)");
  v.value("rotation", rotation, -1.000001, 1.000001,
          "camera orientation in the field frame, row-major 3x3 (columns: camera x right, y down, "
          "z optical axis, in field coordinates)");
  v.value("position", position, -1e3, 1e3, "camera centre in the field frame (m)");
  v.value("field_rms_px", field_rms_px, -1, 1e4,
          "reprojection RMS of the field tags the pose was solved from (px; -1: not measured)");
  v.value("field_tags", field_tags, 0, 100000, "number of field tags the camera pose was solved from");
  config::section(v, "robot", robot, "the robot's tracker: tag on the trunk");
  config::section(v, "human", human, "the human's tracker: tag worn face up (e.g. on a cap), published at the waist");
}

void Calibration::validate(const std::string& where) const {
  const int dict = dictionary_size(dictionary, where, "dictionary");
  if (cx < 0 || cx > width || cy < 0 || cy > height)
    throw_input(where, "cx, cy", num(cx) + ", " + num(cy),
                "principal point outside the " + std::to_string(width) + "x" + std::to_string(height) + " image");
  const size_t nd = distortion.size();
  if (!(nd == 0 || nd == 4 || nd == 5 || nd == 8 || nd == 12 || nd == 14))
    throw_input(where, "distortion", list_text(distortion), "expected 0, 4, 5, 8, 12 or 14 coefficients");
  if (rotation.size() != 9)
    throw_input(where, "rotation", list_text(rotation), "expected 9 values (row-major 3x3)");
  if (position.size() != 3) throw_input(where, "position", list_text(position), "expected [x, y, z]");
  // A proper rotation: R^T R = I, det = +1 (to the precision a YAML file keeps).
  const auto& R = rotation;
  double worst = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += R[size_t(3 * k + i)] * R[size_t(3 * k + j)];
      worst = std::max(worst, std::fabs(d - (i == j ? 1.0 : 0.0)));
    }
  const double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                     R[2] * (R[3] * R[7] - R[4] * R[6]);
  if (worst > 1e-4 || det < 0)
    throw_input(where, "rotation", list_text(rotation), "not a rotation matrix (orthonormal, det +1)");
  check_mount(robot, where, "robot", dict);
  check_mount(human, where, "human", dict);
  if (robot.tag == human.tag)
    throw_input(where, "human.tag", std::to_string(human.tag), "the robot's tracker wears the same tag");
  if (robot.id == human.id)
    throw_input(where, "human.id", human.id, "the robot's tracker has the same id");
}

Calibration load_calibration(const std::string& path) {
  Calibration c;
  config::load_file(path, c);
  c.validate(path);
  return c;
}

void save_calibration(const std::string& path, Calibration c) {
  c.validate(path);
  write_file_atomic(path, config::to_yaml(c, "s2c tracker calibration (s2c tracker calibrate)"));
}

std::vector<FieldTag> load_field_tags(const std::string& path, int min_tags) {
  const std::string text = read_file(path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!root.IsMap())
    throw InputError(path + ": expected a mapping of tag id to [x, y] or [x, y, yaw_deg]");
  std::vector<FieldTag> out;
  std::set<int> seen;
  for (const auto& kv : root) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "?";
    const std::string where = path + ":" + std::to_string(kv.first.Mark().line + 1);
    FieldTag t;
    try {
      size_t used = 0;
      t.id = std::stoi(key, &used);
      if (used != key.size() || t.id < 0) throw std::invalid_argument(key);
    } catch (const std::exception&) {
      throw_input(where, "tag id", key, "expected a tag id (an integer >= 0)");
    }
    if (!seen.insert(t.id).second) throw_input(where, "tag id", key, "appears twice");
    const YAML::Node& v = kv.second;
    if (!v.IsSequence() || (v.size() != 2 && v.size() != 3)) {
      std::string shown = v.IsScalar() ? v.Scalar() : YAML::Dump(v);
      for (char& c : shown)
        if (c == '\n') c = ' ';
      throw_input(where, key, shown, "expected [x, y] or [x, y, yaw_deg]");
    }
    double vals[3] = {0, 0, 0};
    for (size_t i = 0; i < v.size(); ++i) {
      const std::string s = v[i].IsScalar() ? v[i].Scalar() : "?";
      try {
        size_t used = 0;
        vals[i] = std::stod(s, &used);
        if (used != s.size() || !std::isfinite(vals[i]) || std::fabs(vals[i]) > 1e3)
          throw std::invalid_argument(s);
      } catch (const std::exception&) {
        throw_input(where, key + "[" + std::to_string(i) + "]", s, "expected a number (m, or deg for yaw)");
      }
    }
    t.x = vals[0];
    t.y = vals[1];
    t.yaw_deg = vals[2];
    out.push_back(t);
  }
  if (int(out.size()) < min_tags)
    throw_input(path, "tags", std::to_string(out.size()),
                "need at least " + std::to_string(min_tags) + " field tags at known points");
  return out;
}

}  // namespace s2c::tracker
