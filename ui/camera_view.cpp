#include "ui/camera_view.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "ui/skin.h"

namespace s2c::ui {

namespace {
using V3 = std::array<double, 3>;
V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 unit(const V3& a) {
  const double n = std::sqrt(dot(a, a));
  return {a[0] / n, a[1] / n, a[2] / n};
}
}  // namespace

PinholeView look_at(const V3& position, const V3& target, const V3& right, double f, int width,
                    int height) {
  PinholeView v;
  v.width = width;
  v.height = height;
  v.f = f;
  v.cx = 0.5 * width - 0.5;
  v.cy = 0.5 * height - 0.5;
  const V3 z = unit(sub(target, position));
  const V3 x = unit(sub(right, V3{z[0] * dot(right, z), z[1] * dot(right, z), z[2] * dot(right, z)}));
  const V3 y = cross(z, x);
  for (int r = 0; r < 3; ++r) {
    v.rotation[size_t(3 * r + 0)] = x[size_t(r)];
    v.rotation[size_t(3 * r + 1)] = y[size_t(r)];
    v.rotation[size_t(3 * r + 2)] = z[size_t(r)];
  }
  v.position = position;
  return v;
}

CameraView::CameraView(FieldScene& scene, int width, int height, int supersample)
    : scene_(scene), width_(width), height_(height), ss_(supersample) {
  if (ss_ < 1 || ss_ > 8) throw std::invalid_argument("CameraView: supersample must be 1 .. 8");
  scene_.set_offscreen_size(width * ss_, height * ss_);
  mjv_defaultScene(&scn_);
  mjv_defaultOption(&opt_);
  mjv_defaultCamera(&cam_);
  mjr_defaultContext(&con_);
  opt_.geomgroup[kHiddenGroup] = 0;
}

CameraView::~CameraView() {
  if (gl_model_) {
    mjr_freeContext(&con_);
    mjv_freeScene(&scn_);
  }
}

void CameraView::render(const PinholeView& cam, std::vector<unsigned char>& rgb) {
  if (!scene_.built()) throw std::logic_error("CameraView: the scene is not built");
  if (cam.width > width_ || cam.height > height_)
    throw std::invalid_argument("CameraView: a " + std::to_string(cam.width) + "x" +
                                std::to_string(cam.height) + " frame exceeds " + std::to_string(width_) +
                                "x" + std::to_string(height_));
  const mjModel* m = scene_.model();
  if (m != gl_model_) {
    if (gl_model_) {
      mjr_freeContext(&con_);
      mjv_freeScene(&scn_);
      mjv_defaultScene(&scn_);
      mjr_defaultContext(&con_);
    }
    mjv_makeScene(m, &scn_, m->ngeom + 100);
    mjr_makeContext(m, &con_, mjFONTSCALE_100);
    gl_model_ = m;
  }
  mjr_setBuffer(mjFB_OFFSCREEN, &con_);
  mjv_updateScene(m, scene_.data(), &opt_, nullptr, &cam_, mjCAT_ALL, &scn_);
  // The GL camera from the intrinsics, at s times the size: frustum at
  // `near` whose height spans the rows (f = H near / (top - bottom)) and
  // whose centre puts the principal point at (cx, cy) in OpenCV pixel
  // coordinates; a block of s x s pixels averages to one whose centre is at
  // s * c + (s - 1) / 2 in the large frame.
  const int s = ss_;
  const double W = double(cam.width) * s, H = double(cam.height) * s, f = cam.f * s;
  const double cx = s * cam.cx + 0.5 * (s - 1), cy = s * cam.cy + 0.5 * (s - 1);
  const double near = 0.05, span = H * near / f;
  const double top = (cy + 0.5) * span / H;
  const double halfw = 0.5 * (W / H) * span;
  mjvGLCamera g{};
  const auto& R = cam.rotation;
  for (int k = 0; k < 3; ++k) {
    g.pos[k] = float(cam.position[size_t(k)]);
    g.forward[k] = float(R[size_t(3 * k + 2)]);  // camera z
    g.up[k] = float(-R[size_t(3 * k + 1)]);      // minus camera y (image down)
  }
  g.frustum_near = float(near);
  g.frustum_far = 50.f;
  g.frustum_top = float(top);
  g.frustum_bottom = float(top - span);
  g.frustum_center = float((0.5 * W - 0.5 - cx) * 2 * halfw / W);
  scn_.camera[0] = scn_.camera[1] = g;
  const int w = cam.width * s, h = cam.height * s;
  const mjrRect vp{0, 0, w, h};
  mjr_render(vp, &scn_, &con_);
  flipped_.resize(size_t(w) * size_t(h) * 3);
  mjr_readPixels(flipped_.data(), nullptr, vp, &con_);
  // Top-down rows, each s x s block averaged.
  rgb.assign(size_t(cam.width) * size_t(cam.height) * 3, 0);
  std::vector<unsigned> acc(size_t(cam.width) * 3);
  for (int r = 0; r < cam.height; ++r) {
    std::fill(acc.begin(), acc.end(), 0u);
    for (int dy = 0; dy < s; ++dy) {
      const unsigned char* src = flipped_.data() + size_t(h - 1 - (r * s + dy)) * size_t(w) * 3;
      for (int c = 0; c < cam.width; ++c)
        for (int dx = 0; dx < s; ++dx)
          for (int k = 0; k < 3; ++k) acc[size_t(3 * c + k)] += src[size_t(3 * (c * s + dx) + k)];
    }
    const unsigned n = unsigned(s * s);
    unsigned char* dst = rgb.data() + size_t(r) * size_t(cam.width) * 3;
    for (size_t i = 0; i < acc.size(); ++i) dst[i] = (unsigned char)((acc[i] + n / 2) / n);
  }
}

}  // namespace s2c::ui
