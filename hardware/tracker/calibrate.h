// `s2c tracker calibrate`'s two steps, as functions of images and files:
//
//   intrinsics  OpenCV's standard chessboard calibration (findChessboardCorners,
//               cornerSubPix, calibrateCamera) over several views of a printed
//               chessboard; the RMS reprojection error is reported and stored.
//   field       the camera's pose in the field frame from tags laid flat at
//               known field points (load_field_tags), seen in one or more
//               frames of the mounted camera: every corner of every field tag
//               found, solvePnP over all of them together.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "hardware/tracker/calibration.h"
#include "hardware/tracker/tracker.h"

namespace s2c::tracker {

// The image files of a folder (sorted by name: .png .jpg .jpeg .bmp .tif
// .tiff .pgm .ppm), or the path itself when it is a file. InputError naming
// the path when it does not exist or a folder holds no image.
std::vector<std::string> image_files(const std::string& path);
// Whether a file name ends in one of those extensions.
bool is_image_name(const std::string& path);
// Reads an image (8-bit, as stored); InputError naming the file when it cannot.
cv::Mat read_image(const std::string& path);

struct IntrinsicsReport {
  int views = 0;                        // images the board was found in
  std::vector<std::string> rejected;    // images it was not found in
  double rms_px = 0;                    // calibrateCamera's RMS reprojection error
};

// Chessboard calibration into c (width, height, fx, fy, cx, cy, distortion,
// intrinsics_rms_px). `inner` = inner corners per row and column (e.g. 9x6),
// `square` = the squares' edge (m; only scales the unused board poses).
// InputError naming the file for an unreadable image or one of another size,
// and for fewer than 3 views with the board found.
IntrinsicsReport calibrate_intrinsics(const std::vector<std::string>& files, cv::Size inner,
                                      double square, Calibration& c);
// The same from images already in memory (names for messages).
IntrinsicsReport calibrate_intrinsics(const std::vector<cv::Mat>& images,
                                      const std::vector<std::string>& names, cv::Size inner,
                                      double square, Calibration& c);

struct FieldReport {
  int tags = 0;                  // field tags used
  std::vector<int> missing;      // field tags not seen in any image
  double rms_px = 0;             // reprojection RMS of their corners
  double worst_px = 0;           // largest corner reprojection error
};

// The camera pose (c.rotation, c.position, field_rms_px, field_tags) from the
// field tags detected in `seen` (corners of one or more frames of the same
// camera, c's intrinsics and tag_size). InputError naming `where` when fewer
// than 3 distinct field tags were seen.
FieldReport calibrate_field(const std::vector<Detection>& seen, const std::vector<FieldTag>& field,
                            const std::string& where, Calibration& c);

}  // namespace s2c::tracker
