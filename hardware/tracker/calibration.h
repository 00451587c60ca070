// The overhead camera's calibration file (`s2c tracker calibrate` writes it,
// `s2c tracker run --calib` reads it): the camera's intrinsics, where the
// camera is in the field frame, the fiducial family and size, and which tag
// each tracker wears where. One config struct (config::Visitor), so the file
// is commented YAML, unknown keys and out-of-range values are one-line
// InputErrors naming the file and key, and it can be edited by hand.
//
// Frames. Field: the game's world frame (x along the field, y to the left,
// z up from the floor). Camera: OpenCV's (x right in the image, y down, z
// along the optical axis). Tag: origin at the centre of the black square, x
// toward the printed marker's right edge, y toward its top edge, z out of the
// printed face. A tracker's tag is mounted face up; its position in the
// tracked body's frame (x forward, y left, z up; origin at the point the
// console expects: the robot's trunk centre, the human's waist) is the
// mount's `offset`, its x axis turned by `yaw_offset_deg` from the body's
// forward axis.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "backend/base/config.h"

namespace s2c::tracker {

// One tracker: the tag it wears and where on the body.
struct TagMount {
  std::string id;                           // tracker_id published (console.robot_tracker / human_tracker)
  int tag = 0;                              // fiducial id in the dictionary
  std::vector<double> offset{0, 0, 0};      // tag centre in the body frame (m)
  double yaw_offset_deg = 0;                // tag x axis from the body's forward axis, about z (deg)
  double height = 0;                        // the body point's height above the floor (m; 0: not used)

  void visit(config::Visitor& v) {
    v.value("id", id, {}, "tracker id published on TRACKER_POSE (the console's robot_tracker / human_tracker)");
    v.value("tag", tag, 0, 999, "fiducial id of the tag this tracker wears");
    v.value("offset", offset, -5, 5,
            "tag centre in the tracked body's frame [x forward, y left, z up] (m); the published "
            "position is the body point (robot: trunk centre; human: waist)");
    v.value("yaw_offset_deg", yaw_offset_deg, -180, 180,
            "angle of the tag's x axis (printed marker's right edge) from the body's forward axis (deg)");
    v.value("height", height, 0, 5,
            "height of the body point above the floor, standing (m): position and heading then come from "
            "the tag's corners on the plane height + offset z, which a small tag's apparent size cannot "
            "give as well; 0: from the tag's own solved 3D pose");
  }
};

struct Calibration {
  std::string dictionary = "4x4_50";  // ArUco predefined dictionary
  double tag_size = 0.22;             // edge of the black square (m); with its quiet zone 0.29 m: A3
  int width = 640, height = 480;      // image size the intrinsics belong to (px)
  double fx = 500, fy = 500, cx = 319.5, cy = 239.5;  // pinhole intrinsics (px)
  std::vector<double> distortion{0, 0, 0, 0, 0};    // OpenCV order k1 k2 p1 p2 [k3 ...]
  double intrinsics_rms_px = -1;      // calibrateCamera's RMS reprojection error (-1: not measured)
  // Camera pose in the field frame: rotation (row-major 3x3; its columns are
  // the camera's x, y, z axes in field coordinates) and the camera centre.
  std::vector<double> rotation{1, 0, 0, 0, -1, 0, 0, 0, -1};
  std::vector<double> position{0, 0, 4.5};
  double field_rms_px = -1;           // reprojection RMS of the field tags (-1: not measured)
  int field_tags = 0;                 // how many field tags the pose was solved from
  TagMount robot{"robot", 0, {0, 0, 0.09}, 0, 0.30};
  TagMount human{"human", 1, {0, 0, 0.92}, 0, 0.90};

  void visit(config::Visitor& v);
  // Lengths, a proper rotation, an image size the principal point lies in,
  // distinct tags inside the dictionary, distinct tracker ids. InputError
  // naming `where` and the key.
  void validate(const std::string& where) const;
};

// Number of markers in a dictionary name (4x4_50 ...); InputError naming
// `where` and `key` for an unknown name.
int dictionary_size(const std::string& name, const std::string& where, const std::string& key);
// Names accepted for `dictionary`.
std::vector<std::string> dictionary_names();

// Loads and validates. InputError naming the file, key and value.
Calibration load_calibration(const std::string& path);
// Validates, then writes commented YAML atomically (temporary name, rename).
void save_calibration(const std::string& path, Calibration c);

// A tag laid flat on the floor at a known field point, its x axis turned by
// yaw_deg from the field's +x.
struct FieldTag {
  int id = 0;
  double x = 0, y = 0, yaw_deg = 0;
};
// Field points file: a YAML mapping of tag id to [x, y] or [x, y, yaw_deg]
// (metres, degrees), e.g. `3: [-2.0, 1.0]`. InputError naming the file, key
// and value for anything else (a non-integer or duplicate id, a list of
// another length, a non-number, fewer than `min_tags` tags).
std::vector<FieldTag> load_field_tags(const std::string& path, int min_tags = 3);

}  // namespace s2c::tracker
