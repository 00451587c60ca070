// What an ideal overhead camera sees: the FieldScene drawn through a pinhole
// camera given by OpenCV-style intrinsics and a pose in the world frame, read
// back top-down. The tracker's tests and benchmark (hardware/tracker) detect
// fiducials in these frames and compare with the scene's ground truth.
//
// MuJoCo's projection has square pixels and no distortion: fx = fy = f. With
// OpenCV's convention (pixel centres at integer coordinates) the principal
// point of a centred frustum is ((W - 1) / 2, (H - 1) / 2); any (cx, cy) is
// drawn exactly by an off-centre frustum.
//
// Supersampling: MuJoCo samples textures at pixel centres (a fiducial's
// edges land on whole pixels, up to half a pixel off), where a real sensor
// integrates light over each pixel. With `supersample` = s > 1 each frame is
// drawn s times larger and every s x s block averaged, as a sensor would.
//
// Needs a current OpenGL context (ui::HeadlessGl) for its whole life.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <vector>

#include "ui/scene.h"

namespace s2c::ui {

struct PinholeView {
  int width = 640, height = 480;
  double f = 500;                    // focal length (px)
  double cx = 319.5, cy = 239.5;     // principal point (px, OpenCV convention)
  // Camera axes in world coordinates, row-major 3x3 whose columns are the
  // camera's x (image right), y (image down) and z (optical axis).
  std::array<double, 9> rotation{1, 0, 0, 0, -1, 0, 0, 0, -1};
  std::array<double, 3> position{0, 0, 4.5};  // camera centre (m)
};

// A nadir-ish camera at `position` looking at `target`, image x along the
// world direction `right` (projected to be perpendicular to the view).
PinholeView look_at(const std::array<double, 3>& position, const std::array<double, 3>& target,
                    const std::array<double, 3>& right, double f, int width, int height);

class CameraView {
 public:
  // Frames up to width x height, each drawn at supersample times that size
  // (the scene's offscreen buffer is resized).
  CameraView(FieldScene& scene, int width, int height, int supersample = 1);
  ~CameraView();
  CameraView(const CameraView&) = delete;
  CameraView& operator=(const CameraView&) = delete;

  // Draws the scene as posed now (after FieldScene::forward) through `cam`
  // and returns RGB rows top-down (3 bytes a pixel). The scene must be built
  // (FieldScene::ensure).
  void render(const PinholeView& cam, std::vector<unsigned char>& rgb);

 private:
  FieldScene& scene_;
  int width_, height_, ss_;
  const mjModel* gl_model_ = nullptr;
  mjvScene scn_;
  mjvOption opt_;
  mjvCamera cam_;
  mjrContext con_;
  std::vector<unsigned char> flipped_;
};

}  // namespace s2c::ui
