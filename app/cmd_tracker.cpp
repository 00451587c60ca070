// `s2c tracker`: an overhead camera as the tracking system (hardware/tracker).
//   calibrate  chessboard intrinsics and/or the field frame from floor tags,
//              into a calibration YAML written atomically;
//   run        frames from a camera, a video or a folder through the tracker
//              onto TRACKER_POSE, stamped at exposure, latency reported;
//   marker     the printable tag images.
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/stop_signal.h"
#include "backend/base/error.h"
#include "backend/base/fileio.h"
#include "backend/comm/bus.h"
#include "hardware/tracker/calibrate.h"
#include "hardware/tracker/calibration.h"
#include "hardware/tracker/runner.h"
#include "hardware/tracker/tracker.h"

namespace s2c::app {
namespace {

struct TrackerOptions {
  // calibrate
  std::vector<std::string> chessboard;
  std::string pattern = "9x6";
  double square = 0.025;
  std::vector<std::string> field_images;
  std::string field_points;
  std::string from;
  std::string out;
  std::string dictionary;
  double tag_size = 0;
  int robot_tag = -1, human_tag = -1;
  // run
  std::string calib, source, lcm;
  double rate = 0, duration = 0, report_s = 5;
  int64_t frames = 0;
  // marker
  std::vector<int> ids;
  int px_per_bit = 40;
  std::string marker_dir = ".";
};

cv::Size parse_pattern(const std::string& s) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 2 ||
      h < 2 || w > 100 || h > 100)
    throw_input("--pattern", "pattern", s, "expected inner corners COLSxROWS, e.g. 9x6");
  return {w, h};
}

std::vector<std::string> images_of(const std::vector<std::string>& paths) {
  std::vector<std::string> out;
  for (const std::string& p : paths)
    for (const std::string& f : tracker::image_files(p)) out.push_back(f);
  return out;
}

void run_calibrate(const TrackerOptions& o) {
  if (o.chessboard.empty() && o.field_points.empty())
    throw_input("s2c tracker calibrate", "--chessboard / --field-points", "",
                "give chessboard images (intrinsics), field tags (field frame), or both");
  if (!o.field_points.empty() && o.field_images.empty())
    throw_input("s2c tracker calibrate", "--field-image", "", "--field-points needs the camera's frame(s) of those tags");
  tracker::Calibration c = o.from.empty() ? tracker::Calibration{} : tracker::load_calibration(o.from);
  if (!o.dictionary.empty()) {
    tracker::dictionary_size(o.dictionary, "--dictionary", "dictionary");
    c.dictionary = o.dictionary;
  }
  if (o.tag_size != 0) {
    if (!(o.tag_size >= 0.01 && o.tag_size <= 2))
      throw_input("--tag-size", "tag_size", std::to_string(o.tag_size), "expected 0.01 .. 2 m");
    c.tag_size = o.tag_size;
  }
  if (o.robot_tag >= 0) c.robot.tag = o.robot_tag;
  if (o.human_tag >= 0) c.human.tag = o.human_tag;
  c.validate(o.from.empty() ? std::string("s2c tracker calibrate") : o.from);

  if (!o.chessboard.empty()) {
    if (!(o.square > 0 && o.square < 1))
      throw_input("--square", "square", std::to_string(o.square), "expected the square's edge in metres (0 .. 1)");
    const auto files = images_of(o.chessboard);
    const auto rep = tracker::calibrate_intrinsics(files, parse_pattern(o.pattern), o.square, c);
    for (const std::string& r : rep.rejected)
      std::printf("s2c tracker calibrate: no %s chessboard found in %s (skipped)\n", o.pattern.c_str(), r.c_str());
    std::printf("intrinsics: %d of %zu images, %dx%d, fx %.2f fy %.2f cx %.2f cy %.2f px, "
                "RMS reprojection error %.3f px\n",
                rep.views, files.size(), c.width, c.height, c.fx, c.fy, c.cx, c.cy, rep.rms_px);
  }
  if (!o.field_points.empty()) {
    const auto field = tracker::load_field_tags(o.field_points);
    const auto files = images_of(o.field_images);
    tracker::TagDetector det(c.dictionary);
    std::vector<tracker::Detection> seen;
    for (const std::string& f : files) {
      const cv::Mat img = tracker::read_image(f);
      if (img.cols != c.width || img.rows != c.height)
        throw_input(f, "image size", std::to_string(img.cols) + "x" + std::to_string(img.rows),
                    "the intrinsics are for " + std::to_string(c.width) + "x" + std::to_string(c.height));
      for (const auto& d : det.detect(img)) seen.push_back(d);
    }
    const auto rep = tracker::calibrate_field(seen, field, files.front(), c);
    for (int id : rep.missing)
      std::printf("s2c tracker calibrate: field tag %d of %s not seen\n", id, o.field_points.c_str());
    std::printf("field: camera at (%.3f, %.3f, %.3f) m from %d tags, reprojection RMS %.3f px (worst %.3f px)\n",
                c.position[0], c.position[1], c.position[2], rep.tags, rep.rms_px, rep.worst_px);
  }
  tracker::save_calibration(o.out, c);
  std::printf("wrote %s\n", o.out.c_str());
}

void print_summary(const char* what, const tracker::LatencySummary& s) {
  if (s.frames == 0) {
    std::printf("s2c tracker: %s: no frames\n", what);
    return;
  }
  std::printf("s2c tracker: %s: %lld frames at %.1f Hz; robot seen %.0f %%, human seen %.0f %%; "
              "exposure->publish latency median %.2f ms, p99 %.2f ms, max %.2f ms\n",
              what, (long long)s.frames, s.rate_hz, 100.0 * double(s.valid[0]) / double(s.frames),
              100.0 * double(s.valid[1]) / double(s.frames), s.median_ms, s.p99_ms, s.max_ms);
  std::fflush(stdout);
}

void run_tracker(const TrackerOptions& o) {
  const tracker::Calibration c = tracker::load_calibration(o.calib);
  if (o.rate < 0 || o.rate > 1000) throw_input("--rate", "rate", std::to_string(o.rate), "expected 0 .. 1000 Hz");
  if (o.duration < 0) throw_input("--duration", "duration", std::to_string(o.duration), "expected >= 0 s");
  if (o.report_s <= 0) throw_input("--report", "report", std::to_string(o.report_s), "expected > 0 s");
  tracker::FrameSource src(o.source, c.width, c.height, o.rate);
  comm::Bus bus(o.lcm);
  tracker::TrackerRunner runner(c, bus);
  std::printf("s2c tracker: %s (%s, %.1f Hz) -> TRACKER_POSE on %s; trackers '%s' (tag %d), '%s' (tag %d), "
              "%s %.3f m tags\n",
              o.source.c_str(), src.camera() ? "camera" : "file", src.rate_hz(), o.lcm.c_str(), c.robot.id.c_str(),
              c.robot.tag, c.human.id.c_str(), c.human.tag, c.dictionary.c_str(), c.tag_size);
  std::fflush(stdout);
  StopOnSignal stop;
  std::atomic<bool>& flag = stop.flag();
  int64_t max_frames = o.frames;
  if (o.duration > 0) {
    const int64_t by_time = int64_t(o.duration * src.rate_hz() + 0.5);
    max_frames = max_frames > 0 ? std::min(max_frames, by_time) : by_time;
  }
  const auto total = runner.run(src, flag, max_frames, o.report_s,
                                [](const tracker::LatencySummary& s) { print_summary("last interval", s); });
  print_summary("total", total);
  if (bus.publish_failures() > 0)
    std::printf("s2c tracker: %lld publish failures (%s)\n", (long long)bus.publish_failures(),
                bus.last_publish_failure().c_str());
}

void run_marker(const TrackerOptions& o) {
  const std::string dict = o.dictionary.empty() ? tracker::Calibration{}.dictionary : o.dictionary;
  tracker::TagDetector det(dict);
  if (o.px_per_bit < 2 || o.px_per_bit > 1000)
    throw_input("--px-per-bit", "px_per_bit", std::to_string(o.px_per_bit), "expected 2 .. 1000");
  make_dirs(o.marker_dir);
  for (int id : o.ids) {
    const cv::Mat img = det.marker(id, o.px_per_bit);
    const std::string path = o.marker_dir + "/tag_" + dict + "_" + std::to_string(id) + ".png";
    std::vector<unsigned char> png;
    cv::imencode(".png", img, png);
    write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    std::printf("wrote %s (%dx%d px: the black square is %d px = %d bits; print it so that it measures "
                "tag_size)\n",
                path.c_str(), img.cols, img.rows, det.cells() * o.px_per_bit, det.cells());
  }
}

}  // namespace

void add_tracker_command(CLI::App& app) {
  static TrackerOptions o;
  auto* cmd = app.add_subcommand("tracker", "An overhead camera as the tracking system: fiducials -> TRACKER_POSE");
  cmd->require_subcommand(1);
  cmd->footer(
      "ArUco tags (OpenCV's cv::aruco) on the robot's trunk and on the human, seen by a fixed overhead\n"
      "camera; docs/HARDWARE.md, 'Tracking with an overhead camera'. Bad input exits 2.");

  auto* cal = cmd->add_subcommand("calibrate", "Camera intrinsics (chessboard) and field frame (floor tags) -> YAML");
  cal->add_option("--chessboard", o.chessboard, "chessboard images: files or folders (intrinsics)");
  cal->add_option("--pattern", o.pattern, "the chessboard's inner corners, COLSxROWS")->capture_default_str();
  cal->add_option("--square", o.square, "the chessboard squares' edge (m)")->capture_default_str();
  cal->add_option("--field-image", o.field_images, "frames of the mounted camera showing the floor tags: files or folders");
  cal->add_option("--field-points", o.field_points, "YAML: tag id -> [x, y] or [x, y, yaw_deg] of the floor tags (m, deg)");
  cal->add_option("--from", o.from, "start from this calibration (e.g. keep its intrinsics, redo the field frame)");
  cal->add_option("--dictionary", o.dictionary, "tag family (default 4x4_50)");
  cal->add_option("--tag-size", o.tag_size, "edge of the printed black square (m; default 0.22)");
  cal->add_option("--robot-tag", o.robot_tag, "tag id on the robot's trunk (default 0)");
  cal->add_option("--human-tag", o.human_tag, "tag id the human wears (default 1)");
  cal->add_option("--out", o.out, "calibration YAML to write (atomically)")->required();
  cal->footer(
      "Intrinsics: OpenCV's calibrateCamera over the chessboard views (the board found in at least 3);\n"
      "the RMS reprojection error is printed and stored. Field frame: solvePnP over every corner of the\n"
      "floor tags seen (at least 3 of the --field-points file) with the intrinsics. Mount offsets and\n"
      "tracker ids are keys of the written file (robot.offset, human.offset, ...), edited by hand.");
  cal->callback([] { run_calibrate(o); });

  auto* run = cmd->add_subcommand("run", "Publish TRACKER_POSE for both trackers from camera frames");
  run->add_option("--calib", o.calib, "calibration YAML (s2c tracker calibrate)")->required();
  run->add_option("--source", o.source, "/dev/videoN or a camera index (V4L2), a video file, or a folder of images")
      ->required();
  run->add_option("--lcm", o.lcm,
                  "LCM URL (udpm://239.255.76.67:7667?ttl=0; development machines: only inside lcm-netns)")
      ->required();
  run->add_option("--rate", o.rate, "files and folders: frames per second (0: the video's, 30 for a folder)")
      ->capture_default_str();
  run->add_option("--frames", o.frames, "stop after this many frames (0: the source's end or Ctrl-C)");
  run->add_option("--duration", o.duration, "stop after this many seconds of frames (0: no limit)");
  run->add_option("--report", o.report_s, "seconds between latency lines")->capture_default_str();
  run->footer(
      "One TRACKER_POSE per tracker per frame: position of the body point (mount offset applied),\n"
      "heading as a quaternion about z, valid = false when the tag was not decoded (occluded, out of\n"
      "view), utime = the frame's exposure time (a V4L2 camera's buffer timestamp; for files, when the\n"
      "frame's turn came). Each report line gives the exposure-to-publish latency.");
  run->callback([] { run_tracker(o); });

  auto* marker = cmd->add_subcommand("marker", "Write printable tag images (PNG) with their quiet zone");
  marker->add_option("--id", o.ids, "tag ids (repeatable)")->required();
  marker->add_option("--dictionary", o.dictionary, "tag family (default 4x4_50)");
  marker->add_option("--px-per-bit", o.px_per_bit, "pixels per bit of the pattern")->capture_default_str();
  marker->add_option("--out", o.marker_dir, "folder for tag_DICT_ID.png")->capture_default_str();
  marker->callback([] { run_marker(o); });
}

}  // namespace s2c::app
