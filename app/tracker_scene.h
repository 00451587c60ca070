// The tracker's simulated overhead camera, where ui/ and hardware/tracker
// meet: the UI's FieldScene with the calibration's fiducials on the robot's
// trunk and the human (and, for the field calibration, tags on the floor),
// drawn through the calibration's pinhole camera (ui::CameraView). Used by
// `s2c bench tracker` and tests/tracker; the ground truth is the pose given.
//
// Needs a current OpenGL context (ui::HeadlessGl). The calibration's camera
// must be MuJoCo-drawable: fx = fy, no distortion.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "hardware/tracker/calibration.h"
#include "hardware/tracker/tracker.h"
#include "ui/camera_view.h"
#include "ui/scene.h"

namespace s2c::app {

// The ideal camera of a calibration: at `position` looking at `target`,
// image x along the field's +x, focal length f.
inline tracker::Calibration overhead_calibration(const std::array<double, 3>& position,
                                                 const std::array<double, 3>& target, double f,
                                                 int width, int height) {
  const ui::PinholeView v = ui::look_at(position, target, {1, 0, 0}, f, width, height);
  tracker::Calibration c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = v.f;
  c.cx = v.cx;
  c.cy = v.cy;
  c.distortion = {0, 0, 0, 0, 0};
  c.rotation.assign(v.rotation.begin(), v.rotation.end());
  c.position.assign(v.position.begin(), v.position.end());
  return c;
}

// The simulated setup of the tests and the benchmark: a 640x480 camera with
// a wide lens (f = 380 px, 80 degrees across) on a ceiling 5 m above the
// field, aimed at its centre, which keeps a human's head in view up to the
// boundary; the planar robot's tag on its hull top (trunk centre 0.30 m,
// hull top 0.39 m: 2 mm of mount above it), the human's on a plate above the
// head (waist 0.90 m, head top 1.81 m: the plate at 1.82 m).
inline tracker::Calibration simulated_setup() {
  tracker::Calibration c = overhead_calibration({0.05, -0.2, 5.0}, {0.0, 0.0, 0.0}, 380, 640, 480);
  c.robot.offset = {0, 0, 0.092};
  c.robot.height = 0.30;
  c.human.offset = {0, 0, 0.92};
  c.human.height = 0.90;
  return c;
}

class TrackerScene {
 public:
  // Each frame is drawn 4x larger and averaged down (ui::CameraView): a
  // sensor's pixels integrate light, MuJoCo samples textures at pixel centres.
  static constexpr int kSupersample = 4;
  // White around the black square, in bits: the printout's one (s2c tracker
  // marker) and one more of the white plate it is glued to. With one alone,
  // the go2's legs beside the tag pull its corners (heading errors to 4 deg).
  static constexpr int kQuietCells = 2;

  // `truth`: the camera and the mounts drawn; `robot_model`: the robot's
  // model (planar, go2, ...); `floor`: field tags laid on the floor;
  // `supersample` 1 draws four times faster for live use, corners to about
  // half a pixel.
  TrackerScene(const tracker::Calibration& truth, game::Rules rules, sim::SimConfig sim,
               const std::string& robot_model, const std::vector<tracker::FieldTag>& floor = {},
               int supersample = kSupersample)
      : truth_(truth), variant_(rules.variant.empty() ? "symmetric" : rules.variant),
        scene_(std::move(rules), std::move(sim), ui::UiConfig{}),
        view_(scene_, truth.width, truth.height, supersample) {
    if (truth.fx != truth.fy) throw std::invalid_argument("TrackerScene: MuJoCo draws square pixels (fx = fy)");
    tracker::TagDetector det(truth.dictionary);
    const int cell = 16;
    const double scale = double(det.cells() + 2 * kQuietCells) / det.cells();
    auto tag = [&](const std::string& target, int id, std::array<double, 3> pos, double yaw) {
      const cv::Mat img = det.marker(id, cell, kQuietCells);
      ui::SceneTag t;
      t.target = target;
      t.pos = pos;
      t.yaw = yaw;
      t.size = truth.tag_size * scale;
      t.side = img.cols;
      t.gray.assign(img.data, img.data + img.total());
      return t;
    };
    constexpr double kDeg = M_PI / 180;
    std::vector<ui::SceneTag> tags;
    for (const tracker::TagMount* m : {&truth.robot, &truth.human})
      tags.push_back(tag(m == &truth.robot ? "robot" : "human", m->tag,
                         {m->offset[0], m->offset[1], m->offset[2]}, m->yaw_offset_deg * kDeg));
    for (const tracker::FieldTag& f : floor) tags.push_back(tag("venue", f.id, {f.x, f.y, 0.001}, f.yaw_deg * kDeg));
    scene_.set_tags(std::move(tags));
    ui::SceneSpec spec;
    spec.game = variant_;
    spec.models = {robot_model, "human"};
    spec.robot = 0;
    scene_.ensure(spec);
    scene_.pose_at_spawns();
    for (int k = 0; k < 3; ++k) {
      cam_.position[size_t(k)] = truth.position[size_t(k)];
      for (int j = 0; j < 3; ++j) cam_.rotation[size_t(3 * k + j)] = truth.rotation[size_t(3 * k + j)];
    }
    cam_.width = truth.width;
    cam_.height = truth.height;
    cam_.f = truth.fx;
    cam_.cx = truth.cx;
    cam_.cy = truth.cy;
  }

  // Player p (0 robot, 1 human) at (x, y) facing yaw; standing height.
  void pose(int p, double x, double y, double yaw) {
    const float pos[3] = {float(x), float(y), 0.f};
    const float q[4] = {float(std::cos(0.5 * yaw)), 0, 0, float(std::sin(0.5 * yaw))};
    scene_.pose(p, pos, q, float(yaw), {});
  }

  // The frame as the camera sees it now (BGR, top-down).
  cv::Mat frame() {
    scene_.forward();
    view_.render(cam_, rgb_);
    cv::Mat rgb(truth_.height, truth_.width, CV_8UC3, rgb_.data());
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    return bgr;
  }

  // Where the tracked point of player p is now (trunk body origin; m) and
  // its heading (rad), from the scene's kinematics.
  std::array<double, 4> truth(int p) const {
    const mjData* d = scene_.data();
    const int b = scene_.trunk_body(p);
    const double* x = d->xpos + 3 * b;
    const double* R = d->xmat + 9 * b;
    return {x[0], x[1], x[2], std::atan2(R[3], R[0])};
  }

  ui::FieldScene& scene() { return scene_; }
  const ui::FieldScene& scene() const { return scene_; }

 private:
  tracker::Calibration truth_;
  std::string variant_;
  ui::FieldScene scene_;
  ui::CameraView view_;
  ui::PinholeView cam_;
  std::vector<unsigned char> rgb_;
};

}  // namespace s2c::app
