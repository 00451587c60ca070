// Frames to files: MP4 video through OpenCV's VideoWriter (FFmpeg backend,
// H.264 'avc1' when the FFmpeg build has an encoder for it, else MPEG-4
// 'mp4v') and PNG screenshots through OpenCV's imwrite. Both are atomic: the
// data goes to a temporary name in the same folder and is renamed on close,
// so a crash never leaves a half-written file under the final name.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace cv {
class VideoWriter;
}

namespace s2c::ui {

class VideoRecorder {
 public:
  // Creates parent folders. InputError naming the path when it does not end
  // in .mp4; std::runtime_error when no MP4 encoder opens.
  VideoRecorder(const std::string& path, int width, int height, double fps);
  ~VideoRecorder();  // closes (keeps the video) when close() was not called
  VideoRecorder(const VideoRecorder&) = delete;
  VideoRecorder& operator=(const VideoRecorder&) = delete;

  // One frame of RGB pixels, width x height, rows bottom-up (OpenGL order).
  void add_gl_rgb(const std::vector<unsigned char>& rgb);
  // Finishes the file and renames it to the final path.
  void close();
  // Drops the partial file (nothing appears under the final path).
  void discard();

  int frames() const { return frames_; }
  const std::string& path() const { return path_; }
  const std::string& codec() const { return codec_; }

 private:
  std::string path_, tmp_, codec_;
  int width_, height_, frames_ = 0;
  std::unique_ptr<cv::VideoWriter> writer_;
};

// Writes an RGB image (rows bottom-up, OpenGL order) as PNG, atomically.
void write_png_gl_rgb(const std::string& path, const std::vector<unsigned char>& rgb, int width,
                      int height);

}  // namespace s2c::ui
