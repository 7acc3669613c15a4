#include "twin/render/gl_renderer.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <vector>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include "twin/render/egl_context.h"

namespace props {
namespace {

// Shaded meshes: a key light from above, a fill light from the eye, and a little ambient.
// Both sides are lit (a mesh's winding need not be outward).
const char* kMeshVertex = R"(#version 330 core
layout(location = 0) in vec3 position_M;
layout(location = 1) in vec3 normal_M;
uniform mat4 X_WM;
uniform mat3 R_WM;
uniform mat4 view_projection;
out vec3 p_W;
out vec3 n_W;
void main() {
  vec4 p = X_WM * vec4(position_M, 1.0);
  p_W = p.xyz;
  n_W = R_WM * normal_M;
  gl_Position = view_projection * p;
}
)";

const char* kMeshFragment = R"(#version 330 core
in vec3 p_W;
in vec3 n_W;
uniform vec3 color;
uniform vec3 eye_W;
uniform vec3 view_dir_W;  // orthographic: the viewing direction; zero: perspective
out vec4 frag;
void main() {
  vec3 n = normalize(n_W);
  vec3 v = dot(view_dir_W, view_dir_W) > 0.0 ? -view_dir_W : normalize(eye_W - p_W);
  if (dot(n, v) < 0.0) n = -n;
  vec3 key = normalize(vec3(0.35, -0.55, 1.0));
  float diffuse = 0.62 * max(dot(n, key), 0.0) + 0.30 * max(dot(n, v), 0.0);
  float specular = 0.18 * pow(max(dot(n, normalize(key + v)), 0.0), 32.0);
  float sky = 0.5 + 0.5 * n.z;  // hemisphere ambient: lighter facing up
  vec3 c = color * (0.16 + 0.10 * sky + diffuse) + vec3(specular);
  frag = vec4(min(c, vec3(1.0)), 1.0);
}
)";

// Polylines: each segment is a quad `width` pixels wide in screen space, two triangles whose
// corners the vertex shader pushes sideways from the segment (no geometry shader: on llvmpipe
// that stage runs on one thread and costs more than the rest of the frame).
const char* kLineVertex = R"(#version 330 core
layout(location = 0) in vec3 this_W;
layout(location = 1) in vec3 other_W;
layout(location = 2) in vec3 color_in;
layout(location = 3) in float side;
uniform mat4 view_projection;
uniform vec2 viewport_px;
uniform float width_px;
out vec3 color_g;
void main() {
  color_g = color_in;
  vec4 a = view_projection * vec4(this_W, 1.0);
  vec4 b = view_projection * vec4(other_W, 1.0);
  if (a.w <= 0.0 || b.w <= 0.0) { gl_Position = vec4(0.0, 0.0, 2.0, 1.0); return; }  // clipped
  vec2 d = (b.xy / b.w - a.xy / a.w) * viewport_px;
  if (dot(d, d) < 1e-12) d = vec2(1.0, 0.0);
  vec2 offset = side * normalize(vec2(-d.y, d.x)) * width_px / viewport_px;
  // A small pull towards the eye keeps a path on a surface in front of it.
  gl_Position = vec4(a.xy + offset * a.w, a.z - 2e-4 * a.w, a.w);
}
)";

const char* kLineFragment = R"(#version 330 core
in vec3 color_g;
out vec4 frag;
void main() { frag = vec4(color_g, 1.0); }
)";

GLuint compile(GLenum type, const char* source) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    throw RenderError(std::string("OpenGL: a shader does not compile: ") + log);
  }
  return s;
}

GLuint link(std::initializer_list<std::pair<GLenum, const char*>> stages) {
  const GLuint p = glCreateProgram();
  std::vector<GLuint> shaders;
  for (const auto& [type, source] : stages) {
    shaders.push_back(compile(type, source));
    glAttachShader(p, shaders.back());
  }
  glLinkProgram(p);
  for (GLuint s : shaders) glDeleteShader(s);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    glDeleteProgram(p);
    throw RenderError(std::string("OpenGL: a program does not link: ") + log);
  }
  return p;
}

Eigen::Vector3f toFloat(const Rgb8& c) {
  return Eigen::Vector3f(c[0], c[1], c[2]) / 255.0f;
}

// GPU buffers of one mesh or polyline: interleaved attributes, two vec3 each.
struct Buffer {
  GLuint vao = 0, vbo = 0;
  GLsizei count = 0;
};

Buffer upload(const std::vector<Eigen::Vector3f>& a, const std::vector<Eigen::Vector3f>& b) {
  std::vector<float> data(6 * a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::memcpy(&data[6 * i], a[i].data(), 3 * sizeof(float));
    std::memcpy(&data[6 * i + 3], b[i].data(), 3 * sizeof(float));
  }
  Buffer buf;
  buf.count = static_cast<GLsizei>(a.size());
  glGenVertexArrays(1, &buf.vao);
  glGenBuffers(1, &buf.vbo);
  glBindVertexArray(buf.vao);
  glBindBuffer(GL_ARRAY_BUFFER, buf.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(),
               GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                        reinterpret_cast<const void*>(3 * sizeof(float)));
  glBindVertexArray(0);
  return buf;
}

// A polyline as two triangles a segment: each corner holds its end, the other end, its colour
// and its side (+1 or -1, flipped at the far end, whose direction to the other end is reversed).
Buffer uploadRibbon(const ScenePolyline& l) {
  const std::size_t n = l.points_W.size();
  std::vector<float> data;
  data.reserve(n > 1 ? 60 * (n - 1) : 0);
  auto corner = [&](std::size_t here, std::size_t there, float side) {
    const Eigen::Vector3f c = toFloat(here < l.colors.size() ? l.colors[here] : Rgb8{0, 0, 0});
    const Eigen::Vector3f& p = l.points_W[here];
    const Eigen::Vector3f& q = l.points_W[there];
    data.insert(data.end(), {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), c.x(), c.y(), c.z(), side});
  };
  for (std::size_t i = 0; i + 1 < n; ++i) {
    corner(i, i + 1, 1.0f);
    corner(i, i + 1, -1.0f);
    corner(i + 1, i, -1.0f);
    corner(i, i + 1, -1.0f);
    corner(i + 1, i, 1.0f);
    corner(i + 1, i, -1.0f);
  }
  Buffer buf;
  buf.count = static_cast<GLsizei>(data.size() / 10);
  glGenVertexArrays(1, &buf.vao);
  glGenBuffers(1, &buf.vbo);
  glBindVertexArray(buf.vao);
  glBindBuffer(GL_ARRAY_BUFFER, buf.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(),
               GL_STATIC_DRAW);
  const GLsizei stride = 10 * sizeof(float);
  const int sizes[4] = {3, 3, 3, 1};
  std::size_t offset = 0;
  for (GLuint a = 0; a < 4; ++a) {
    glEnableVertexAttribArray(a);
    glVertexAttribPointer(a, sizes[a], GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offset * sizeof(float)));
    offset += static_cast<std::size_t>(sizes[a]);
  }
  glBindVertexArray(0);
  return buf;
}

void release(Buffer& b) {
  glDeleteBuffers(1, &b.vbo);
  glDeleteVertexArrays(1, &b.vao);
  b = {};
}

}  // namespace

struct GlRenderer::Impl {
  std::unique_ptr<EglContext> egl;
  std::string gl_renderer;
  int width = 0, height = 0, samples = 0;
  GLuint msaa_fbo = 0, msaa_color = 0, msaa_depth = 0;
  GLuint resolve_fbo = 0, resolve_color = 0;
  GLuint mesh_program = 0, line_program = 0;
  std::vector<Buffer> mesh_buffers, line_buffers;
  std::uint64_t uploaded_version = 0;
  std::vector<std::uint8_t> rows;

  void uploadScene(const Scene& scene) {
    if (uploaded_version == scene.geometry_version && scene.geometry_version != 0 &&
        mesh_buffers.size() == scene.meshes.size() && line_buffers.size() == scene.lines.size()) {
      return;
    }
    for (Buffer& b : mesh_buffers) release(b);
    for (Buffer& b : line_buffers) release(b);
    mesh_buffers.clear();
    line_buffers.clear();
    for (const SceneMesh& m : scene.meshes) {
      mesh_buffers.push_back(upload(m.mesh.positions_M, m.mesh.normals_M));
    }
    for (const ScenePolyline& l : scene.lines) line_buffers.push_back(uploadRibbon(l));
    uploaded_version = scene.geometry_version;
  }
};

GlRenderer::GlRenderer(const RendererOptions& options) : impl_(std::make_unique<Impl>()) {
  if (options.width < 16 || options.height < 16 || options.width > 8192 || options.height > 8192) {
    throw std::invalid_argument("image size " + std::to_string(options.width) + "x" +
                                std::to_string(options.height) +
                                ": expected 16 to 8192 pixels each way");
  }
  std::string platform = options.platform;
  if (const char* env = std::getenv("PROPS_EGL_PLATFORM"); env && *env) platform = env;
  Impl& m = *impl_;
  m.egl = std::make_unique<EglContext>(platform);
  m.width = options.width;
  m.height = options.height;
  const GLubyte* name = glGetString(GL_RENDERER);
  m.gl_renderer = name ? reinterpret_cast<const char*>(name) : "unknown";

  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  m.samples = std::clamp(options.samples, 0, static_cast<int>(max_samples));

  // The multisampled frame (colour and depth) and the single-sampled one it resolves into.
  glGenRenderbuffers(1, &m.msaa_color);
  glBindRenderbuffer(GL_RENDERBUFFER, m.msaa_color);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, m.samples, GL_RGBA8, m.width, m.height);
  glGenRenderbuffers(1, &m.msaa_depth);
  glBindRenderbuffer(GL_RENDERBUFFER, m.msaa_depth);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, m.samples, GL_DEPTH_COMPONENT24, m.width,
                                   m.height);
  glGenFramebuffers(1, &m.msaa_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m.msaa_fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m.msaa_color);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m.msaa_depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw RenderError("OpenGL: the multisampled framebuffer is incomplete");
  }
  glGenRenderbuffers(1, &m.resolve_color);
  glBindRenderbuffer(GL_RENDERBUFFER, m.resolve_color);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, m.width, m.height);
  glGenFramebuffers(1, &m.resolve_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m.resolve_fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m.resolve_color);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw RenderError("OpenGL: the resolve framebuffer is incomplete");
  }
  m.mesh_program = link({{GL_VERTEX_SHADER, kMeshVertex}, {GL_FRAGMENT_SHADER, kMeshFragment}});
  m.line_program = link({{GL_VERTEX_SHADER, kLineVertex}, {GL_FRAGMENT_SHADER, kLineFragment}});
  if (glGetError() != GL_NO_ERROR) throw RenderError("OpenGL: setting up the renderer failed");
}

GlRenderer::~GlRenderer() {
  Impl& m = *impl_;
  m.egl->makeCurrent();
  for (Buffer& b : m.mesh_buffers) release(b);
  for (Buffer& b : m.line_buffers) release(b);
  glDeleteProgram(m.mesh_program);
  glDeleteProgram(m.line_program);
  glDeleteFramebuffers(1, &m.msaa_fbo);
  glDeleteFramebuffers(1, &m.resolve_fbo);
  const GLuint rbs[] = {m.msaa_color, m.msaa_depth, m.resolve_color};
  glDeleteRenderbuffers(3, rbs);
}

int GlRenderer::width() const {
  return impl_->width;
}
int GlRenderer::height() const {
  return impl_->height;
}
int GlRenderer::samples() const {
  return impl_->samples;
}
const std::string& GlRenderer::platform() const {
  return impl_->egl->platform();
}
const std::string& GlRenderer::glRenderer() const {
  return impl_->gl_renderer;
}

void GlRenderer::clear(const Rgb8& color) {
  impl_->egl->makeCurrent();
  const Eigen::Vector3f c = toFloat(color);
  glBindFramebuffer(GL_FRAMEBUFFER, impl_->msaa_fbo);
  glViewport(0, 0, impl_->width, impl_->height);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(c.x(), c.y(), c.z(), 1.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

void GlRenderer::draw(const Scene& scene, const Camera& camera, int x, int y, int w, int h) {
  Impl& m = *impl_;
  m.egl->makeCurrent();
  if (w <= 0 || h <= 0) {
    x = 0;
    y = 0;
    w = m.width;
    h = m.height;
  }
  m.uploadScene(scene);
  glBindFramebuffer(GL_FRAMEBUFFER, m.msaa_fbo);
  // OpenGL counts rows from the bottom.
  glViewport(x, m.height - y - h, w, h);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  if (m.samples > 0) glEnable(GL_MULTISAMPLE);

  const Eigen::Matrix4f view_projection =
      camera.projection(static_cast<double>(w) / h) * camera.view();
  const Eigen::Vector3f eye = camera.eye_W.cast<float>();
  Eigen::Vector3f view_dir = Eigen::Vector3f::Zero();
  if (camera.orthographic) view_dir = (camera.target_W - camera.eye_W).normalized().cast<float>();

  glUseProgram(m.mesh_program);
  const GLint u_X = glGetUniformLocation(m.mesh_program, "X_WM");
  const GLint u_R = glGetUniformLocation(m.mesh_program, "R_WM");
  const GLint u_vp = glGetUniformLocation(m.mesh_program, "view_projection");
  const GLint u_color = glGetUniformLocation(m.mesh_program, "color");
  glUniformMatrix4fv(u_vp, 1, GL_FALSE, view_projection.data());
  glUniform3fv(glGetUniformLocation(m.mesh_program, "eye_W"), 1, eye.data());
  glUniform3fv(glGetUniformLocation(m.mesh_program, "view_dir_W"), 1, view_dir.data());
  for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
    const SceneMesh& sm = scene.meshes[i];
    if (m.mesh_buffers[i].count == 0) continue;
    const Eigen::Matrix4f X = sm.X_WM.matrix().cast<float>();
    const Eigen::Matrix3f R = sm.X_WM.linear().cast<float>();
    glUniformMatrix4fv(u_X, 1, GL_FALSE, X.data());
    glUniformMatrix3fv(u_R, 1, GL_FALSE, R.data());
    glUniform3fv(u_color, 1, toFloat(sm.color).data());
    glBindVertexArray(m.mesh_buffers[i].vao);
    glDrawArrays(GL_TRIANGLES, 0, m.mesh_buffers[i].count);
  }

  glUseProgram(m.line_program);
  glUniformMatrix4fv(glGetUniformLocation(m.line_program, "view_projection"), 1, GL_FALSE,
                     view_projection.data());
  const Eigen::Vector2f viewport(0.5f * static_cast<float>(w), 0.5f * static_cast<float>(h));
  glUniform2fv(glGetUniformLocation(m.line_program, "viewport_px"), 1, viewport.data());
  const GLint u_width = glGetUniformLocation(m.line_program, "width_px");
  // Lines that ignore depth are drawn last, over everything.
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) glDisable(GL_DEPTH_TEST);
    for (std::size_t i = 0; i < scene.lines.size(); ++i) {
      const ScenePolyline& l = scene.lines[i];
      if (l.on_top != (pass == 1) || m.line_buffers[i].count < 6) continue;
      glUniform1f(u_width, 0.5f * l.width_px);
      glBindVertexArray(m.line_buffers[i].vao);
      glDrawArrays(GL_TRIANGLES, 0, m.line_buffers[i].count);
    }
  }
  glBindVertexArray(0);
  glEnable(GL_DEPTH_TEST);
}

void GlRenderer::finish() {
  impl_->egl->makeCurrent();
  glFinish();
}

void GlRenderer::read(RgbImage& image) {
  Impl& m = *impl_;
  m.egl->makeCurrent();
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.msaa_fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m.resolve_fbo);
  glBlitFramebuffer(0, 0, m.width, m.height, 0, 0, m.width, m.height, GL_COLOR_BUFFER_BIT,
                    GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.resolve_fbo);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  // RGBA is the framebuffer's own layout: the driver copies it without converting.
  const std::size_t w = static_cast<std::size_t>(m.width);
  m.rows.resize(4 * w * m.height);
  glReadPixels(0, 0, m.width, m.height, GL_RGBA, GL_UNSIGNED_BYTE, m.rows.data());
  if (glGetError() != GL_NO_ERROR) throw RenderError("OpenGL: reading the frame back failed");
  image.width = m.width;
  image.height = m.height;
  image.rgb.resize(3 * w * m.height);
  // OpenGL's first row is the bottom one.
  for (int yy = 0; yy < m.height; ++yy) {
    const std::uint8_t* src = &m.rows[4 * w * (m.height - 1 - yy)];
    std::uint8_t* dst = &image.rgb[3 * w * yy];
    for (std::size_t x = 0; x < w; ++x) {
      dst[3 * x] = src[4 * x];
      dst[3 * x + 1] = src[4 * x + 1];
      dst[3 * x + 2] = src[4 * x + 2];
    }
  }
}

RgbImage GlRenderer::render(const Scene& scene, const Camera& camera) {
  clear(scene.background);
  draw(scene, camera);
  RgbImage image;
  read(image);
  return image;
}

}  // namespace props
