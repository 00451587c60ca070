// A headless OpenGL context: EGL on Mesa's surfaceless platform
// (eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA); the default
// display does not exist without a window system). MuJoCo then renders into
// its own offscreen framebuffer. No window, no X server, no GPU needed
// (llvmpipe software rendering works).
#pragma once

#include <string>

namespace s2c::ui {

// Several may exist (each its own context on the process's one display);
// make_current() switches between them.
class HeadlessGl {
 public:
  // Creates the display, a desktop-OpenGL context and makes it current on the
  // calling thread. std::runtime_error with the EGL step and error code when
  // any step fails.
  HeadlessGl();
  ~HeadlessGl();
  HeadlessGl(const HeadlessGl&) = delete;
  HeadlessGl& operator=(const HeadlessGl&) = delete;

  void make_current();
  // GL_RENDERER / GL_VERSION of the context (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)").
  std::string renderer() const;

 private:
  void* display_ = nullptr;
  void* context_ = nullptr;
};

}  // namespace s2c::ui
