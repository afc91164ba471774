#pragma once
/// @file
/// A headless OpenGL context: EGL on Mesa's surfaceless platform, so that MuJoCo can render
/// without an X server, a window or an environment variable.

#include <EGL/egl.h>

namespace ppos::render {

/// An OpenGL (desktop, compatibility profile) context made current on the constructing thread,
/// with no surface: MuJoCo renders into its own offscreen framebuffer. The display is
/// eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA), which Mesa provides with or without a
/// GPU (llvmpipe). Not copyable; the context is released in the destructor.
class EglContext {
 public:
  /// Throws std::runtime_error naming the EGL call that failed and its error code, with a hint
  /// at the Debian packages (libegl1, libegl-mesa0, libgl1-mesa-dri).
  EglContext();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  /// Makes the context current on the calling thread (several contexts may live on one thread).
  void make_current();

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

}  // namespace ppos::render
