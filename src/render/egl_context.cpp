#include "ppos/render/egl_context.hpp"

#include <EGL/eglext.h>

#include <cstdio>
#include <stdexcept>
#include <string>

namespace ppos::render {

namespace {

[[noreturn]] void fail(const std::string& call) {
  char code[16];
  std::snprintf(code, sizeof(code), "0x%04x", static_cast<unsigned>(eglGetError()));
  throw std::runtime_error("EglContext: " + call + " failed (EGL error " + code +
                           "); headless rendering needs Mesa's EGL (Debian: libegl1 "
                           "libegl-mesa0 libgl1-mesa-dri)");
}

}  // namespace

EglContext::EglContext() {
  // The platform is chosen here rather than through EGL_PLATFORM, so that a user need not know.
  const auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_platform_display) fail("eglGetProcAddress(eglGetPlatformDisplayEXT)");
  display_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display_ == EGL_NO_DISPLAY) fail("eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA)");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display_, &major, &minor)) fail("eglInitialize");
  const EGLint config_attributes[] = {EGL_RED_SIZE,
                                      8,
                                      EGL_GREEN_SIZE,
                                      8,
                                      EGL_BLUE_SIZE,
                                      8,
                                      EGL_ALPHA_SIZE,
                                      8,
                                      EGL_DEPTH_SIZE,
                                      24,
                                      EGL_STENCIL_SIZE,
                                      8,
                                      EGL_RENDERABLE_TYPE,
                                      EGL_OPENGL_BIT,
                                      EGL_SURFACE_TYPE,
                                      EGL_PBUFFER_BIT,
                                      EGL_NONE};
  EGLConfig config;
  EGLint count = 0;
  if (!eglChooseConfig(display_, config_attributes, &config, 1, &count) || count < 1) {
    // Some drivers list no pbuffer configs on the surfaceless platform; we need no surface.
    const EGLint any_surface[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    if (!eglChooseConfig(display_, any_surface, &config, 1, &count) || count < 1) {
      fail("eglChooseConfig(EGL_OPENGL_BIT)");
    }
  }
  if (!eglBindAPI(EGL_OPENGL_API)) fail("eglBindAPI(EGL_OPENGL_API)");
  context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, nullptr);
  if (context_ == EGL_NO_CONTEXT) fail("eglCreateContext");
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
    fail("eglMakeCurrent(EGL_NO_SURFACE)");
  }
}

void EglContext::make_current() {
  if (eglGetCurrentContext() == context_) return;
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
    fail("eglMakeCurrent(EGL_NO_SURFACE)");
  }
}

EglContext::~EglContext() {
  if (display_ == EGL_NO_DISPLAY) return;
  if (eglGetCurrentContext() == context_) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
  // No eglTerminate: every context of the process shares this display, and terminating it
  // would invalidate the others; EGL releases it at exit.
}

}  // namespace ppos::render
