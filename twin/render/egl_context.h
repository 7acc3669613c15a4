#pragma once
// An EGL display and an OpenGL 3.3 core context with no surface, made current on this thread.
// Internal to twin/render (the renderer's only contact with EGL).

#include <string>

namespace props {

class EglContext {
 public:
  // platform: auto (a hardware EGL device first, else surfaceless), device or surfaceless.
  // Throws RenderError.
  explicit EglContext(const std::string& platform);
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  const std::string& platform() const { return platform_; }
  // Makes this context current on the calling thread (another renderer's may be).
  void makeCurrent();

 private:
  void* display_ = nullptr;
  void* context_ = nullptr;
  std::string platform_;
};

}  // namespace props
