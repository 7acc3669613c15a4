#include "twin/render/egl_context.h"

#include <cstring>
#include <vector>

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include "twin/render/gl_renderer.h"

namespace props {
namespace {

bool hasExtension(const char* list, const char* name) {
  if (!list) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)); p += n) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

// An initialized display on a hardware EGL device (Mesa's software device is skipped: the
// surfaceless platform gives the same renderer), or EGL_NO_DISPLAY.
EGLDisplay deviceDisplay() {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!hasExtension(client, "EGL_EXT_platform_device")) return EGL_NO_DISPLAY;
  auto query_devices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!query_devices || !get_display) return EGL_NO_DISPLAY;
  EGLint count = 0;
  if (!query_devices(0, nullptr, &count) || count <= 0) return EGL_NO_DISPLAY;
  std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count));
  if (!query_devices(count, devices.data(), &count)) return EGL_NO_DISPLAY;
  for (EGLint i = 0; i < count; ++i) {
    const char* ext = query_device_string ? query_device_string(devices[i], EGL_EXTENSIONS) : "";
    if (hasExtension(ext, "EGL_MESA_device_software")) continue;
    EGLDisplay d = get_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
    if (d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr)) return d;
  }
  return EGL_NO_DISPLAY;
}

EGLDisplay surfacelessDisplay() {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!hasExtension(client, "EGL_MESA_platform_surfaceless")) return EGL_NO_DISPLAY;
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_display) return EGL_NO_DISPLAY;
  EGLDisplay d = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr)) return d;
  return EGL_NO_DISPLAY;
}

}  // namespace

EglContext::EglContext(const std::string& platform) {
  if (platform != "auto" && platform != "device" && platform != "surfaceless") {
    throw RenderError("unknown EGL platform '" + platform +
                      "' (expected auto, device or surfaceless)");
  }
  EGLDisplay d = EGL_NO_DISPLAY;
  if (platform != "surfaceless") {
    d = deviceDisplay();
    if (d != EGL_NO_DISPLAY) platform_ = "device";
  }
  if (d == EGL_NO_DISPLAY && platform != "device") {
    d = surfacelessDisplay();
    if (d != EGL_NO_DISPLAY) platform_ = "surfaceless";
  }
  if (d == EGL_NO_DISPLAY) {
    throw RenderError(platform == "device" ? "no hardware EGL device"
                                           : "no EGL display (neither a device nor surfaceless)");
  }
  display_ = d;
  if (!eglBindAPI(EGL_OPENGL_API)) {
    throw RenderError("EGL: the OpenGL API is not available");
  }
  const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configs = 0;
  if (!eglChooseConfig(d, config_attribs, &config, 1, &configs) || configs < 1) {
    config = nullptr;  // EGL_KHR_no_config_context: a context without a config
  }
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                    3,
                                    EGL_CONTEXT_MINOR_VERSION,
                                    3,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                    EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                    EGL_NONE};
  EGLContext c = eglCreateContext(d, config, EGL_NO_CONTEXT, context_attribs);
  if (c == EGL_NO_CONTEXT) {
    throw RenderError("EGL: no OpenGL 3.3 core context on the " + platform_ + " platform");
  }
  if (!eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, c)) {
    eglDestroyContext(d, c);
    throw RenderError("EGL: the context cannot be made current without a surface");
  }
  context_ = c;
}

void EglContext::makeCurrent() {
  if (eglGetCurrentContext() == context_) return;
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
    throw RenderError("EGL: the context cannot be made current");
  }
}

// The display stays initialized: EGL hands every caller the same display, and terminating it
// would pull it from under another renderer of this process.
EglContext::~EglContext() {
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(display_, context_);
}

}  // namespace props
