// The fiducial tracker: pure functions from a camera frame to TRACKER_POSE.
//
//   TagDetector det(calib.dictionary);
//   std::vector<Detection> tags = det.detect(frame);        // ArUco (OpenCV 4.6 cv::aruco)
//   std::array<TrackerSample, 2> s = track(tags, calib);    // robot, human (valid = seen)
//   bus.publish(comm::channel::kTrackerPose, to_message(s[0], exposure_utime));
//
// Each tag's pose comes from solvePnP (the four corners of a square of known
// size) with the camera's intrinsics and distortion, then the camera-to-field
// transform of the calibration. A tracker's sample is its tag's pose moved to
// the body point by the mount offset; its heading is the tag's x axis on the
// floor, less the mount's yaw offset; the orientation published is that
// heading alone (the console uses only the heading; the robot's tilt comes
// from its IMU). A tracker whose tag is not in the frame (occluded, out of
// view, not decoded) is `valid = false`.
//
// Mounts with a `height`: a 20-pixel tag's apparent size gives its distance
// only to a few per cent (4 cm at 5 m), which an off-axis view turns into a
// lateral error. A tag on a body that stays upright on a flat floor is at a
// known height, so its corners' rays are cut with that horizontal plane:
// position and heading from those four floor-plane points (exact in the
// camera's geometry). z is then the mount's height: solvePnP's z (kept as
// `z_solved`) is off by several centimetres at that size, which the
// console's fall check (trunk below game.min_height) would take for a fall;
// tilt from the robot's IMU still shows one.
#pragma once

#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "backend/comm/messages.h"
#include "hardware/tracker/calibration.h"

namespace s2c::tracker {

// One decoded tag: its id and the image corners of the black square in the
// printed order top-left, top-right, bottom-right, bottom-left (px, OpenCV
// convention: pixel centres at integer coordinates).
struct Detection {
  int id = -1;
  std::array<cv::Point2f, 4> corners;
};

class TagDetector {
 public:
  // InputError for an unknown dictionary name (calibration.h's list).
  explicit TagDetector(const std::string& dictionary);
  // Every tag of the dictionary in `image` (8-bit gray or BGR), corners
  // refined to sub-pixel accuracy.
  std::vector<Detection> detect(const cv::Mat& image) const;
  // The printable marker: the black square with its bit pattern, `cell_px`
  // pixels per bit, inside a white quiet zone of `quiet_cells` bits on each
  // side (the detector needs one). 8-bit gray, (bits + 2 + 2 quiet) * cell_px
  // pixels square, row 0 at the marker's top edge.
  cv::Mat marker(int id, int cell_px, int quiet_cells = 1) const;
  // Bits across the black square including its one-bit black border (6 for 4x4).
  int cells() const { return dict_->markerSize + 2; }
  int size() const { return dict_->bytesList.rows; }

 private:
  cv::Ptr<cv::aruco::Dictionary> dict_;
  cv::Ptr<cv::aruco::DetectorParameters> params_;
};

// A tag's pose in the field frame.
struct TagPose {
  int id = -1;
  cv::Matx33d R;       // tag axes in field coordinates (columns)
  cv::Vec3d p;         // centre of the black square (m)
  double reproj_px = 0;  // RMS distance of the corners from the solved square's projection
};

cv::Matx33d camera_rotation(const Calibration& c);  // camera axes in the field frame
cv::Vec3d camera_position(const Calibration& c);
cv::Matx33d camera_matrix(const Calibration& c);

// The pose of one detected tag of edge `tag_size`; nullopt when solvePnP fails.
std::optional<TagPose> tag_pose(const Detection& d, const Calibration& c);
// Heading (rad, about field z, 0 along +x) of a tag's x axis on the floor.
double heading_of(const cv::Matx33d& R);

// One tracker's reading of one frame.
struct TrackerSample {
  std::string id;       // tracker id (TagMount::id)
  int tag = -1;
  bool valid = false;   // its tag was decoded in this frame
  double x = 0, y = 0, z = 0;  // the body point in the field frame (m)
  double z_solved = 0;         // its z from solvePnP alone (m)
  double yaw = 0;              // body heading (rad)
  double reproj_px = 0;
};

// The robot's and the human's samples (in that order) from one frame's tags.
// A tag seen twice (a reflection, a second print) makes that tracker invalid
// rather than guessed.
std::array<TrackerSample, 2> track(const std::vector<Detection>& tags, const Calibration& c);

// The TRACKER_POSE message of a sample: position, heading as a quaternion
// about z (w, x, y, z), valid, and `utime` = the frame's exposure time.
s2c_lcm::tracker_pose_t to_message(const TrackerSample& s, int64_t exposure_utime);

}  // namespace s2c::tracker
