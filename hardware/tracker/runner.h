// `s2c tracker run`: frames from a camera, a video file or a folder of
// images through the tracker onto TRACKER_POSE, one message per configured
// tracker per frame, stamped with the frame's exposure time.
//
// Exposure time: for a V4L2 camera the driver's buffer timestamp
// (CLOCK_MONOTONIC, which OpenCV returns as CAP_PROP_POS_MSEC) mapped to the
// wall clock; when a driver gives none, the time the frame was handed over.
// A file or a folder is played at its rate (the video's, or `rate_hz`), each
// frame "exposed" when its turn comes. The exposure-to-publish latency of
// every frame is measured (publish time minus exposure time) and summarized.
#pragma once

#include <opencv2/videoio.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "backend/comm/bus.h"
#include "hardware/tracker/calibration.h"
#include "hardware/tracker/tracker.h"

namespace s2c::tracker {

int64_t wall_us();       // microseconds since the Unix epoch
int64_t monotonic_us();  // CLOCK_MONOTONIC microseconds

struct Frame {
  cv::Mat image;
  int64_t exposure_utime = 0;  // wall clock, µs
  int64_t index = 0;
};

class FrameSource {
 public:
  // `source`: /dev/videoN or a camera index (V4L2, asked for width x height),
  // a folder of images (calibrate.h image_files, played in name order) or
  // one image, or a video file. `rate_hz` > 0 paces files and folders (0: the video's own
  // rate, 30 Hz for a folder). InputError naming the source when it cannot
  // be opened.
  FrameSource(const std::string& source, int width, int height, double rate_hz = 0);
  // The next frame (waits for it: the camera, or the pacing of a file);
  // false at the end of a file or folder, or when the camera stops.
  bool next(Frame& f);
  bool camera() const { return camera_; }
  double rate_hz() const { return rate_hz_; }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  bool camera_ = false;
  double rate_hz_ = 30;
  cv::VideoCapture cap_;
  std::vector<std::string> files_;
  size_t next_file_ = 0;
  int64_t index_ = 0;
  int64_t t0_mono_ = -1;
};

// Exposure-to-publish latency over a run (ms).
struct LatencySummary {
  int64_t frames = 0;
  std::array<int64_t, 2> valid{0, 0};  // frames with the robot's / human's tag decoded
  double median_ms = 0, p99_ms = 0, max_ms = 0, mean_ms = 0;
  double rate_hz = 0;                  // frames per second of wall time
};

class TrackerRunner {
 public:
  // InputError when the calibration does not fit (validated again here).
  TrackerRunner(const Calibration& calib, comm::Bus& bus);
  // Detects, tracks and publishes one frame's two TRACKER_POSE messages.
  // InputError when the frame's size is not the calibration's.
  std::array<TrackerSample, 2> process(const cv::Mat& image, int64_t exposure_utime);
  // Frames until the source ends, `stop` is set or `max_frames` (> 0) have
  // gone; `report` (optional) is called every `report_s` seconds of wall time
  // with the summary of the frames since the previous report.
  LatencySummary run(FrameSource& src, const std::atomic<bool>& stop, int64_t max_frames = 0,
                     double report_s = 5,
                     const std::function<void(const LatencySummary&)>& report = {});
  // Everything since construction.
  LatencySummary total() const;

 private:
  static LatencySummary summarize(const std::vector<double>& lat_ms, int64_t frames, int64_t t0, int64_t t1,
                                  std::array<int64_t, 2> valid);
  Calibration calib_;
  comm::Bus& bus_;
  TagDetector det_;
  std::vector<double> all_, window_;  // latencies (ms); all_ thinned past a million
  int64_t frames_ = 0;
  std::array<int64_t, 2> valid_all_{0, 0}, valid_window_{0, 0};
  int64_t t_first_ = 0, t_last_ = 0, t_window_ = 0;
};

}  // namespace s2c::tracker
