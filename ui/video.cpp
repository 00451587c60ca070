#include "ui/video.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>

#include "backend/base/error.h"
#include "backend/base/fileio.h"

namespace s2c::ui {
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// PATH -> DIR/.NAME.tmp.PID.EXT (same folder, so rename is atomic; same
// extension, so OpenCV picks the right container).
std::string temp_name(const std::string& path, const std::string& ext) {
  std::filesystem::path p(path);
  std::string name = "." + p.filename().string() + ".tmp." + std::to_string(::getpid()) + ext;
  return (p.parent_path() / name).string();
}

void make_parent(const std::string& path) {
  auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) make_dirs(parent.string());
}

cv::Mat gl_to_bgr(const std::vector<unsigned char>& rgb, int width, int height) {
  if (rgb.size() != size_t(width) * size_t(height) * 3)
    throw std::invalid_argument("frame has " + std::to_string(rgb.size()) + " bytes, expected " +
                                std::to_string(size_t(width) * size_t(height) * 3));
  cv::Mat src(height, width, CV_8UC3, const_cast<unsigned char*>(rgb.data()));
  cv::Mat flipped, bgr;
  cv::flip(src, flipped, 0);
  cv::cvtColor(flipped, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

}  // namespace

VideoRecorder::VideoRecorder(const std::string& path, int width, int height, double fps)
    : path_(path), width_(width), height_(height) {
  if (!ends_with(path, ".mp4")) throw_input(path, "video file", path, "expected a name ending in .mp4");
  if (width < 2 || height < 2 || width % 2 || height % 2)
    throw_input(path, "frame size", std::to_string(width) + "x" + std::to_string(height),
                "expected even width and height (H.264/MPEG-4 need them)");
  make_parent(path);
  tmp_ = temp_name(path, ".mp4");
  writer_ = std::make_unique<cv::VideoWriter>();
  for (const char* cc : {"avc1", "mp4v"}) {
    if (writer_->open(tmp_, cv::CAP_FFMPEG, cv::VideoWriter::fourcc(cc[0], cc[1], cc[2], cc[3]), fps,
                      cv::Size(width, height))) {
      codec_ = cc;
      break;
    }
  }
  if (codec_.empty()) {
    std::remove(tmp_.c_str());
    throw std::runtime_error(path + ": OpenCV could not open an MP4 encoder (avc1 or mp4v)");
  }
}

VideoRecorder::~VideoRecorder() {
  try {
    if (writer_) close();
  } catch (...) {
  }
}

void VideoRecorder::add_gl_rgb(const std::vector<unsigned char>& rgb) {
  if (!writer_) throw std::logic_error("VideoRecorder: frame after close");
  writer_->write(gl_to_bgr(rgb, width_, height_));
  ++frames_;
}

void VideoRecorder::close() {
  if (!writer_) return;
  writer_->release();
  writer_.reset();
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) {
    std::remove(tmp_.c_str());
    throw std::runtime_error(path_ + ": cannot rename the finished video: " + ec.message());
  }
}

void VideoRecorder::discard() {
  if (!writer_) return;
  writer_->release();
  writer_.reset();
  std::remove(tmp_.c_str());
}

void write_png_gl_rgb(const std::string& path, const std::vector<unsigned char>& rgb, int width,
                      int height) {
  if (!ends_with(path, ".png")) throw_input(path, "screenshot file", path, "expected a name ending in .png");
  cv::Mat bgr = gl_to_bgr(rgb, width, height);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", bgr, png)) throw std::runtime_error(path + ": PNG encoding failed");
  make_parent(path);
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace s2c::ui
