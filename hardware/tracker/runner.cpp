#include "hardware/tracker/runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <thread>

#include "backend/base/error.h"
#include "backend/comm/messages.h"
#include "hardware/tracker/calibrate.h"

namespace s2c::tracker {

int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

namespace {

// "/dev/video3" -> 3, "2" -> 2, anything else -> -1.
int camera_index(const std::string& s) {
  std::string digits = s;
  if (s.rfind("/dev/video", 0) == 0) digits = s.substr(10);
  if (digits.empty() || digits.size() > 3 ||
      !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
    return -1;
  return std::stoi(digits);
}

void sleep_until_mono(int64_t t_us) {
  const int64_t now = monotonic_us();
  if (t_us > now) std::this_thread::sleep_for(std::chrono::microseconds(t_us - now));
}

}  // namespace

FrameSource::FrameSource(const std::string& source, int width, int height, double rate_hz)
    : name_(source) {
  std::error_code ec;
  const int cam = camera_index(source);
  if (cam >= 0) {
    camera_ = true;
    if (!cap_.open(cam, cv::CAP_V4L2))
      throw_input("--source", "camera", source, "cannot be opened (V4L2)");
    cap_.set(cv::CAP_PROP_FRAME_WIDTH, width);
    cap_.set(cv::CAP_PROP_FRAME_HEIGHT, height);
    const double fps = cap_.get(cv::CAP_PROP_FPS);
    rate_hz_ = fps > 0 ? fps : 30;
  } else if (std::filesystem::is_directory(source, ec) ||
             (std::filesystem::is_regular_file(source, ec) && is_image_name(source))) {
    files_ = image_files(source);
    rate_hz_ = rate_hz > 0 ? rate_hz : 30;
  } else {
    if (!std::filesystem::is_regular_file(source, ec))
      throw_input("--source", "source", source, "no such camera, folder or video file");
    if (!cap_.open(source)) throw_input("--source", "video", source, "cannot be opened as a video");
    const double fps = cap_.get(cv::CAP_PROP_FPS);
    rate_hz_ = rate_hz > 0 ? rate_hz : fps > 0 ? fps : 30;
  }
}

bool FrameSource::next(Frame& f) {
  if (camera_) {
    if (!cap_.read(f.image) || f.image.empty()) return false;
    const int64_t wall = wall_us(), mono = monotonic_us();
    // The driver's buffer timestamp (monotonic ms) when it is plausible.
    const double ts_ms = cap_.get(cv::CAP_PROP_POS_MSEC);
    const int64_t ts_us = int64_t(std::llround(ts_ms * 1000));
    const bool plausible = ts_ms > 0 && ts_us <= mono && mono - ts_us < 1'000'000;
    f.exposure_utime = plausible ? wall - (mono - ts_us) : wall;
  } else {
    // Pacing: frame k is due k / rate after the first.
    const int64_t mono = monotonic_us();
    if (t0_mono_ < 0) t0_mono_ = mono;
    sleep_until_mono(t0_mono_ + int64_t(std::llround(double(index_) * 1e6 / rate_hz_)));
    f.exposure_utime = wall_us();  // its turn: "exposed" now, whatever reading it costs
    if (!files_.empty()) {
      if (next_file_ >= files_.size()) return false;
      f.image = read_image(files_[next_file_++]);
    } else if (!cap_.read(f.image) || f.image.empty()) {
      return false;
    }
  }
  f.index = index_++;
  return true;
}

TrackerRunner::TrackerRunner(const Calibration& calib, comm::Bus& bus)
    : calib_(calib), bus_(bus), det_(calib.dictionary) {
  calib_.validate("calibration");
}

std::array<TrackerSample, 2> TrackerRunner::process(const cv::Mat& image, int64_t exposure_utime) {
  if (image.cols != calib_.width || image.rows != calib_.height)
    throw_input("--source", "frame size", std::to_string(image.cols) + "x" + std::to_string(image.rows),
                "the calibration is for " + std::to_string(calib_.width) + "x" +
                    std::to_string(calib_.height) + " frames");
  const auto samples = track(det_.detect(image), calib_);
  for (const TrackerSample& s : samples)
    bus_.publish(comm::channel::kTrackerPose, to_message(s, exposure_utime));
  const int64_t now = wall_us();
  const double lat = double(now - exposure_utime) * 1e-3;
  if (frames_++ == 0) t_first_ = now;
  if (window_.empty()) t_window_ = now;
  t_last_ = now;
  all_.push_back(lat);
  window_.push_back(lat);
  // Hours at camera rate: keep every other sample past a million (the
  // median and p99 of a uniform thinning stand for the whole run).
  if (all_.size() >= 1'000'000) {
    for (size_t i = 0; 2 * i < all_.size(); ++i) all_[i] = all_[2 * i];
    all_.resize((all_.size() + 1) / 2);
  }
  for (int k = 0; k < 2; ++k)
    if (samples[size_t(k)].valid) {
      ++valid_all_[size_t(k)];
      ++valid_window_[size_t(k)];
    }
  return samples;
}

LatencySummary TrackerRunner::summarize(const std::vector<double>& lat_ms, int64_t frames, int64_t t0,
                                        int64_t t1, std::array<int64_t, 2> valid) {
  LatencySummary s;
  s.frames = frames;
  s.valid = valid;
  if (lat_ms.empty()) return s;
  std::vector<double> v = lat_ms;
  std::sort(v.begin(), v.end());
  s.median_ms = v[v.size() / 2];
  s.p99_ms = v[std::min(v.size() - 1, size_t(std::ceil(0.99 * double(v.size()))) - 1)];
  s.max_ms = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  s.mean_ms = sum / double(v.size());
  if (t1 > t0 && frames > 1) s.rate_hz = double(frames - 1) / (double(t1 - t0) * 1e-6);
  return s;
}

LatencySummary TrackerRunner::total() const {
  return summarize(all_, frames_, t_first_, t_last_, valid_all_);
}

LatencySummary TrackerRunner::run(FrameSource& src, const std::atomic<bool>& stop, int64_t max_frames,
                                  double report_s,
                                  const std::function<void(const LatencySummary&)>& report) {
  Frame f;
  int64_t n = 0;
  while (!stop.load() && (max_frames <= 0 || n < max_frames) && src.next(f)) {
    process(f.image, f.exposure_utime);
    ++n;
    if (report && double(t_last_ - t_window_) * 1e-6 >= report_s) {
      report(summarize(window_, int64_t(window_.size()), t_window_, t_last_, valid_window_));
      window_.clear();
      valid_window_ = {0, 0};
    }
  }
  return total();
}

}  // namespace s2c::tracker
