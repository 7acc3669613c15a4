#pragma once
// The OpenGL renderer: an EGL context with no window (the EGL device platform on a GPU, else
// Mesa's surfaceless platform, which renders on the CPU with llvmpipe), OpenGL 3.3 core, a
// multisampled framebuffer resolved and read back into an RgbImage. Shaded meshes with two
// lights, and polylines drawn as screen-space ribbons of a set width.
//
// One renderer owns one context and makes it current for each call; use it from one thread.

#include <memory>
#include <stdexcept>
#include <string>

#include "twin/png/png_writer.h"
#include "twin/render/camera.h"
#include "twin/render/scene.h"

namespace props {

// No EGL display, no OpenGL 3.3 context or a framebuffer that cannot be made: the machine
// cannot render (not bad user input).
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RendererOptions {
  int width = 1280, height = 720;
  int samples = 4;  // multisample anti-aliasing (clamped to what the driver offers; 0: none)
  // auto: a GPU through the EGL device platform when there is one, else surfaceless Mesa;
  // device or surfaceless force one. The PROPS_EGL_PLATFORM environment variable overrides it.
  std::string platform = "auto";
};

class GlRenderer {
 public:
  // Throws RenderError when no context or framebuffer can be made, std::invalid_argument for a
  // size outside 16..8192 pixels.
  explicit GlRenderer(const RendererOptions& options);
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  int width() const;
  int height() const;
  int samples() const;
  // "device" or "surfaceless", and the driver's GL_RENDERER string (e.g. "llvmpipe (LLVM 15...)").
  const std::string& platform() const;
  const std::string& glRenderer() const;

  // Clears the whole frame to the colour.
  void clear(const Rgb8& color);
  // Draws the scene into the viewport (x, y from the top-left corner, w by h pixels); w <= 0 is
  // the whole frame. The camera's aspect is the viewport's.
  void draw(const Scene& scene, const Camera& camera, int x = 0, int y = 0, int w = 0, int h = 0);
  // Waits until the drawing is done (for timing the parts of a frame).
  void finish();
  // Resolves the multisampled frame and reads it back, top row first. Waits for the GPU.
  void read(RgbImage& image);

  // clear, draw the whole frame, read.
  RgbImage render(const Scene& scene, const Camera& camera);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace props
