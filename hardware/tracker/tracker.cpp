#include "hardware/tracker/tracker.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "backend/base/error.h"

namespace s2c::tracker {

TagDetector::TagDetector(const std::string& dictionary) {
  const auto names = dictionary_names();
  int index = -1;
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == dictionary) index = int(i);
  if (index < 0) dictionary_size(dictionary, "tracker", "dictionary");  // throws the InputError
  dict_ = cv::aruco::getPredefinedDictionary(cv::aruco::PREDEFINED_DICTIONARY_NAME(index));
  params_ = cv::aruco::DetectorParameters::create();
  // Sub-pixel corners: a 20-pixel tag's pose is only as good as its corners.
  // The window stays inside one bit of a small tag (3 px) with the next one.
  params_->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  params_->cornerRefinementWinSize = 3;
  params_->cornerRefinementMinAccuracy = 0.01;
  params_->cornerRefinementMaxIterations = 50;
  // Small tags far from the camera: accept candidates down to 1 % of the
  // image's larger side in perimeter (the default 3 % loses them).
  params_->minMarkerPerimeterRate = 0.01;
  // Bits of a 3-pixel cell: sample each on an 8x8 grid and read only its
  // middle (the default 4 samples with a 13 % margin misread blurred edges).
  params_->perspectiveRemovePixelPerCell = 8;
  params_->perspectiveRemoveIgnoredMarginPerCell = 0.3;
}

std::vector<Detection> TagDetector::detect(const cv::Mat& image) const {
  cv::Mat gray;
  if (image.channels() == 3) cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4) cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  else gray = image;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(gray, dict_, corners, ids, params_);
  std::vector<Detection> out(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    out[i].id = ids[i];
    for (int k = 0; k < 4; ++k) out[i].corners[size_t(k)] = corners[i][size_t(k)];
  }
  return out;
}

cv::Mat TagDetector::marker(int id, int cell_px, int quiet_cells) const {
  if (id < 0 || id >= size())
    throw_input("tracker", "tag", std::to_string(id), "not in the dictionary (ids 0.." + std::to_string(size() - 1) + ")");
  cv::Mat m;
  cv::aruco::drawMarker(dict_, id, cells() * cell_px, m, 1);
  cv::Mat out;
  const int q = quiet_cells * cell_px;
  cv::copyMakeBorder(m, out, q, q, q, q, cv::BORDER_CONSTANT, cv::Scalar(255));
  return out;
}

cv::Matx33d camera_rotation(const Calibration& c) {
  cv::Matx33d R;
  for (int i = 0; i < 9; ++i) R.val[i] = c.rotation[size_t(i)];
  return R;
}

cv::Vec3d camera_position(const Calibration& c) { return {c.position[0], c.position[1], c.position[2]}; }

cv::Matx33d camera_matrix(const Calibration& c) { return {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1}; }

std::optional<TagPose> tag_pose(const Detection& d, const Calibration& c) {
  const double h = 0.5 * c.tag_size;
  // The corners as detected (TL, TR, BR, BL), IPPE_SQUARE's order.
  const std::vector<cv::Point3d> obj = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  const std::vector<cv::Point2d> img(d.corners.begin(), d.corners.end());
  const cv::Matx33d K = camera_matrix(c);
  // A tag almost parallel to the image (an overhead camera over a flat tag)
  // is where a square's two poses nearly coincide and IPPE's closed form is
  // off by a fraction of a pixel; so every candidate (IPPE_SQUARE's two and
  // the iterative homography solution) is polished by Levenberg-Marquardt
  // and the one that reprojects best wins.
  std::vector<cv::Mat> rs, ts;
  try {
    cv::solvePnPGeneric(obj, img, K, c.distortion, rs, ts, false, cv::SOLVEPNP_IPPE_SQUARE);
  } catch (const cv::Exception&) {
    rs.clear();
    ts.clear();
  }
  cv::Mat r_it, t_it;
  if (cv::solvePnP(obj, img, K, c.distortion, r_it, t_it, false, cv::SOLVEPNP_ITERATIVE)) {
    rs.push_back(r_it);
    ts.push_back(t_it);
  }
  double best = -1;
  cv::Vec3d rvec, tvec;
  for (size_t i = 0; i < rs.size(); ++i) {
    cv::Mat r = rs[i].clone(), t = ts[i].clone();
    cv::solvePnPRefineLM(obj, img, K, c.distortion, r, t);
    std::vector<cv::Point2d> back;
    cv::projectPoints(obj, r, t, K, c.distortion, back);
    double e2 = 0;
    for (size_t k = 0; k < 4; ++k) {
      const cv::Point2d e = back[k] - img[k];
      e2 += e.dot(e);
    }
    const cv::Vec3d tv(t.reshape(1, 3));
    if (tv[2] <= 0 || !std::isfinite(e2)) continue;  // behind the camera
    if (best < 0 || e2 < best) {
      best = e2;
      rvec = cv::Vec3d(r.reshape(1, 3));
      tvec = tv;
    }
  }
  if (best < 0) return std::nullopt;
  cv::Matx33d Rct;
  cv::Rodrigues(rvec, Rct);
  const cv::Matx33d Rfc = camera_rotation(c);
  TagPose p;
  p.id = d.id;
  p.R = Rfc * Rct;
  p.p = Rfc * tvec + camera_position(c);
  p.reproj_px = std::sqrt(best / 4);
  return p;
}

double heading_of(const cv::Matx33d& R) { return std::atan2(R(1, 0), R(0, 0)); }

namespace {

// Where the rays through `corners` meet the horizontal plane z = `z`
// (field frame); false when a ray runs parallel to it or away from it.
bool on_plane(const Detection& d, const Calibration& c, double z, std::array<cv::Vec3d, 4>& out) {
  std::vector<cv::Point2d> px(d.corners.begin(), d.corners.end()), n;
  cv::undistortPoints(px, n, camera_matrix(c), c.distortion);
  const cv::Matx33d Rfc = camera_rotation(c);
  const cv::Vec3d C = camera_position(c);
  for (size_t k = 0; k < 4; ++k) {
    const cv::Vec3d ray = Rfc * cv::Vec3d(n[k].x, n[k].y, 1.0);
    if (std::fabs(ray[2]) < 1e-9) return false;
    const double lambda = (z - C[2]) / ray[2];
    if (!(lambda > 0)) return false;
    out[k] = C + lambda * ray;
  }
  return true;
}

TrackerSample sample(const TagMount& m, const std::vector<Detection>& tags, const Calibration& c) {
  TrackerSample s;
  s.id = m.id;
  s.tag = m.tag;
  const Detection* found = nullptr;
  for (const Detection& d : tags) {
    if (d.id != m.tag) continue;
    if (found) return s;  // the same tag twice: no guess
    found = &d;
  }
  if (!found) return s;
  const auto pose = tag_pose(*found, c);
  if (!pose) return s;
  constexpr double kDeg = M_PI / 180;
  const double* o = m.offset.data();
  cv::Vec3d centre = pose->p;
  double tag_yaw = heading_of(pose->R);
  std::array<cv::Vec3d, 4> q;
  if (m.height > 0 && on_plane(*found, c, m.height + o[2], q)) {
    centre = 0.25 * (q[0] + q[1] + q[2] + q[3]);
    const cv::Vec3d x_axis = (q[1] - q[0]) + (q[2] - q[3]);  // TL->TR and BL->BR
    tag_yaw = std::atan2(x_axis[1], x_axis[0]);
  }
  double yaw = tag_yaw - m.yaw_offset_deg * kDeg;
  yaw = std::atan2(std::sin(yaw), std::cos(yaw));
  // The body point: the tag centre less the offset, turned by the heading.
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  s.x = centre[0] - (cy * o[0] - sy * o[1]);
  s.y = centre[1] - (sy * o[0] + cy * o[1]);
  // z: solvePnP's, or the mount's height on the plane (a small tag's
  // solved distance is off by several centimetres, enough to look fallen).
  s.z_solved = pose->p[2] - o[2];
  s.z = m.height > 0 ? m.height : s.z_solved;
  s.yaw = yaw;
  s.reproj_px = pose->reproj_px;
  s.valid = std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(s.z) && std::isfinite(s.yaw);
  return s;
}

}  // namespace

std::array<TrackerSample, 2> track(const std::vector<Detection>& tags, const Calibration& c) {
  return {sample(c.robot, tags, c), sample(c.human, tags, c)};
}

s2c_lcm::tracker_pose_t to_message(const TrackerSample& s, int64_t exposure_utime) {
  s2c_lcm::tracker_pose_t m{};
  m.utime = exposure_utime;
  m.tracker_id = s.id;
  m.valid = s.valid;
  if (s.valid) {
    m.position[0] = float(s.x);
    m.position[1] = float(s.y);
    m.position[2] = float(s.z);
    m.orientation[0] = float(std::cos(0.5 * s.yaw));
    m.orientation[3] = float(std::sin(0.5 * s.yaw));
  } else {
    m.orientation[0] = 1;  // a unit quaternion even when nothing is known
  }
  return m;
}

}  // namespace s2c::tracker
