#include "hardware/tracker/calibrate.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "backend/base/error.h"

namespace s2c::tracker {

namespace fs = std::filesystem;

bool is_image_name(const std::string& path) {
  static const std::set<std::string> kExt = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm"};
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  return kExt.count(ext) > 0;
}

std::vector<std::string> image_files(const std::string& path) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return {path};
  if (!fs::is_directory(path, ec)) throw_input(path, "path", path, "no such file or folder");
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(path, ec))
    if (e.is_regular_file() && is_image_name(e.path().string())) out.push_back(e.path().string());
  if (out.empty()) throw_input(path, "folder", path, "holds no image (.png .jpg .bmp .tif .pgm .ppm)");
  std::sort(out.begin(), out.end());
  return out;
}

cv::Mat read_image(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty()) throw_input(path, "image", path, "cannot be read as an image");
  if (m.depth() != CV_8U) throw_input(path, "image", path, "expected an 8-bit image");
  return m;
}

IntrinsicsReport calibrate_intrinsics(const std::vector<std::string>& files, cv::Size inner,
                                      double square, Calibration& c) {
  std::vector<cv::Mat> images;
  for (const std::string& f : files) images.push_back(read_image(f));
  return calibrate_intrinsics(images, files, inner, square, c);
}

IntrinsicsReport calibrate_intrinsics(const std::vector<cv::Mat>& images,
                                      const std::vector<std::string>& names, cv::Size inner,
                                      double square, Calibration& c) {
  IntrinsicsReport rep;
  std::vector<cv::Point3f> board;
  for (int r = 0; r < inner.height; ++r)
    for (int k = 0; k < inner.width; ++k) board.emplace_back(float(k * square), float(r * square), 0.f);
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  cv::Size size;
  for (size_t i = 0; i < images.size(); ++i) {
    cv::Mat gray;
    if (images[i].channels() == 1) gray = images[i];
    else cv::cvtColor(images[i], gray, images[i].channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
    if (size.area() == 0) size = gray.size();
    if (gray.size() != size)
      throw_input(names[i], "image size", std::to_string(gray.cols) + "x" + std::to_string(gray.rows),
                  "the first image is " + std::to_string(size.width) + "x" + std::to_string(size.height));
    std::vector<cv::Point2f> corners;
    const bool found = cv::findChessboardCorners(
        gray, inner, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (!found) {
      rep.rejected.push_back(names[i]);
      continue;
    }
    cv::cornerSubPix(gray, corners, cv::Size(11, 11), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
    obj.push_back(board);
    img.push_back(corners);
  }
  rep.views = int(img.size());
  if (rep.views < 3)
    throw_input(names.empty() ? std::string("chessboard") : names.front(), "chessboard views",
                std::to_string(rep.views),
                "the " + std::to_string(inner.width) + "x" + std::to_string(inner.height) +
                    " inner-corner board was found in fewer than 3 images");
  cv::Mat K, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  rep.rms_px = cv::calibrateCamera(obj, img, size, K, dist, rvecs, tvecs);
  c.width = size.width;
  c.height = size.height;
  c.fx = K.at<double>(0, 0);
  c.fy = K.at<double>(1, 1);
  c.cx = K.at<double>(0, 2);
  c.cy = K.at<double>(1, 2);
  c.distortion.assign(dist.begin<double>(), dist.end<double>());
  c.intrinsics_rms_px = rep.rms_px;
  return rep;
}

FieldReport calibrate_field(const std::vector<Detection>& seen, const std::vector<FieldTag>& field,
                            const std::string& where, Calibration& c) {
  FieldReport rep;
  const double h = 0.5 * c.tag_size;
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  std::set<int> used;
  for (const FieldTag& t : field) {
    const double a = t.yaw_deg * M_PI / 180, ca = std::cos(a), sa = std::sin(a);
    const double local[4][2] = {{-h, h}, {h, h}, {h, -h}, {-h, -h}};  // TL TR BR BL
    bool any = false;
    for (const Detection& d : seen) {
      if (d.id != t.id) continue;
      any = true;
      for (int k = 0; k < 4; ++k) {
        obj.emplace_back(t.x + ca * local[k][0] - sa * local[k][1], t.y + sa * local[k][0] + ca * local[k][1], 0.0);
        img.emplace_back(d.corners[size_t(k)]);
      }
    }
    if (any) used.insert(t.id);
    else rep.missing.push_back(t.id);
  }
  rep.tags = int(used.size());
  if (rep.tags < 3)
    throw_input(where, "field tags seen", std::to_string(rep.tags),
                "need at least 3 of the field points file's tags in the camera's view");
  const cv::Matx33d K = camera_matrix(c);
  cv::Vec3d rvec, tvec;
  if (!cv::solvePnP(obj, img, K, c.distortion, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE))
    throw_input(where, "field tags", std::to_string(rep.tags), "solvePnP found no camera pose");
  // Polish with Levenberg-Marquardt over all corners.
  cv::solvePnPRefineLM(obj, img, K, c.distortion, rvec, tvec);
  std::vector<cv::Point2d> back;
  cv::projectPoints(obj, rvec, tvec, K, c.distortion, back);
  double e2 = 0;
  for (size_t k = 0; k < img.size(); ++k) {
    const cv::Point2d e = back[k] - img[k];
    e2 += e.dot(e);
    rep.worst_px = std::max(rep.worst_px, std::sqrt(e.dot(e)));
  }
  rep.rms_px = std::sqrt(e2 / double(img.size()));
  cv::Matx33d Rcf;  // field -> camera
  cv::Rodrigues(rvec, Rcf);
  const cv::Matx33d Rfc = Rcf.t();
  const cv::Vec3d pos = -(Rfc * tvec);
  c.rotation.assign(Rfc.val, Rfc.val + 9);
  c.position = {pos[0], pos[1], pos[2]};
  c.field_rms_px = rep.rms_px;
  c.field_tags = rep.tags;
  return rep;
}

}  // namespace s2c::tracker
