#include "ui/gl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>

#include <cstdio>
#include <stdexcept>

namespace s2c::ui {
namespace {

[[noreturn]] void fail(const char* step) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "headless OpenGL: %s failed (EGL error 0x%04x)", step,
                unsigned(eglGetError()));
  throw std::runtime_error(buf);
}

}  // namespace

HeadlessGl::HeadlessGl() {
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_display)
    throw std::runtime_error(
        "headless OpenGL: EGL has no eglGetPlatformDisplayEXT (install libegl-mesa0)");
  EGLDisplay dpy = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (dpy == EGL_NO_DISPLAY) fail("eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA)");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(dpy, &major, &minor)) fail("eglInitialize");
  display_ = dpy;
  const EGLint attrs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8,
                          EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8, EGL_DEPTH_SIZE, 24,
                          EGL_STENCIL_SIZE, 8, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig cfg = nullptr;
  EGLint n = 0;
  if (!eglChooseConfig(dpy, attrs, &cfg, 1, &n) || n < 1) {
    // The surfaceless platform may offer configs without pbuffer support;
    // MuJoCo renders to its own framebuffer object, so any GL config will do.
    const EGLint any[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    if (!eglChooseConfig(dpy, any, &cfg, 1, &n) || n < 1) {
      display_ = nullptr;
      fail("eglChooseConfig");
    }
  }
  if (!eglBindAPI(EGL_OPENGL_API)) fail("eglBindAPI(EGL_OPENGL_API)");
  EGLContext ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, nullptr);
  if (ctx == EGL_NO_CONTEXT) {
    display_ = nullptr;
    fail("eglCreateContext");
  }
  context_ = ctx;
  make_current();
}

HeadlessGl::~HeadlessGl() {
  if (!display_) return;
  if (eglGetCurrentContext() == context_)
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (context_) eglDestroyContext(display_, context_);
  // No eglTerminate: the display is one per process and shared by every
  // context on it; terminating it would break the other contexts.
}

void HeadlessGl::make_current() {
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) fail("eglMakeCurrent");
}

std::string HeadlessGl::renderer() const {
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(r ? r : "?") + ", OpenGL " + (v ? v : "?");
}

}  // namespace s2c::ui
