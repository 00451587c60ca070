// Test helpers for the tracker: a scratch folder per test, where a point
// appears in the image, and a flat chessboard seen by a known camera.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "hardware/tracker/tracker.h"

namespace s2c::tracker::test {

// Where a field point appears in a distortion-free camera's image (px).
inline cv::Point pixel_of(const Calibration& c, const cv::Vec3d& field) {
  const cv::Vec3d pc = camera_rotation(c).t() * (field - camera_position(c));
  return {int(std::lround(c.fx * pc[0] / pc[2] + c.cx)), int(std::lround(c.fy * pc[1] / pc[2] + c.cy))};
}

// A folder of its own for the running test, removed afterwards.
struct Scratch {
  std::filesystem::path dir;
  Scratch() {
    dir = std::filesystem::temp_directory_path() /
          ("s2c_tracker_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~Scratch() { std::filesystem::remove_all(dir); }
  std::string path(const std::string& name) const { return (dir / name).string(); }
  // Writes `text` to the file `name` in it; its path.
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
};

// A white image of `size` with the (inner + 1) x (inner + 1)-square board
// whose inner corners lie at (k * square, r * square, 0) drawn through K at
// pose (rvec, tvec), each square an anti-aliased polygon.
inline cv::Mat chessboard_view(const cv::Matx33d& K, cv::Vec3d rvec, cv::Vec3d tvec, cv::Size inner,
                               double square, cv::Size size) {
  cv::Mat img(size, CV_8UC1, cv::Scalar(255));
  for (int r = -1; r < inner.height; ++r)
    for (int k = -1; k < inner.width; ++k) {
      if ((r + k) % 2 != 0) continue;
      const std::vector<cv::Point3d> sq = {{k * square, r * square, 0},
                                           {(k + 1) * square, r * square, 0},
                                           {(k + 1) * square, (r + 1) * square, 0},
                                           {k * square, (r + 1) * square, 0}};
      std::vector<cv::Point2d> px;
      cv::projectPoints(sq, rvec, tvec, K, cv::noArray(), px);
      std::vector<cv::Point> poly;
      for (const auto& p : px) poly.emplace_back(int(std::lround(p.x * 16)), int(std::lround(p.y * 16)));
      cv::fillConvexPoly(img, poly, cv::Scalar(0), cv::LINE_AA, 4);
    }
  return img;
}

// Six views tilted every which way, 0.5 m in front of the camera.
inline std::vector<cv::Mat> chessboard_views(const cv::Matx33d& K, cv::Size inner, double square, cv::Size size) {
  const double tilts[][3] = {{0.1, -0.2, 0.05}, {-0.3, 0.1, 0.2}, {0.25, 0.3, -0.1},
                             {-0.1, -0.35, 0.0}, {0.4, 0.0, 0.3},  {0.0, 0.2, -0.25}};
  std::vector<cv::Mat> out;
  for (const auto& t : tilts)
    out.push_back(chessboard_view(K, {t[0], t[1], t[2]}, {-0.15, -0.09, 0.5}, inner, square, size));
  return out;
}

}  // namespace s2c::tracker::test
