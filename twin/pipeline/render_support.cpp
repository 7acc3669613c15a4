#include "twin/pipeline/render_support.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "twin/cad/die_model.h"
#include "twin/core/error.h"
#include "twin/pipeline/pipeline.h"
#include "twin/render/caption.h"
#include "twin/render/video_writer.h"
#include "twin/scenario/scenario_loader.h"
#include "twin/urdf/urdf_loader.h"

namespace props {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The view's label in a corner of a grid tile.
void label(RgbImage& img, int x, int y, int w, const std::string& text) {
  const int scale = std::max(1, img.height / 480);
  drawText(img, x + w - textWidth(text, scale) - 6 * scale, y + 6 * scale, text, scale,
           Rgb8{60, 60, 60});
}

// A preset framed on the box, or one of the scenario's cameras.
Camera viewCamera(const std::string& view, const Eigen::AlignedBox3d& box, double aspect,
                  const std::vector<CameraEntry>& cameras) {
  for (const CameraEntry& c : cameras) {
    if (c.name == view) return lookAtCamera(c.eye_W, c.target_W, c.up_W, c.fov_y_rad, box);
  }
  return presetCamera(view, box, aspect);
}

// Draws one view (or the 2x2 grid) into the renderer's frame.
void drawView(GlRenderer& r, CellScene& cell, const std::string& view,
              const Eigen::AlignedBox3d& box, const std::vector<CameraEntry>& cameras) {
  const Scene& scene = cell.scene();
  r.clear(scene.background);
  if (view != "grid") {
    r.draw(scene, viewCamera(view, box, static_cast<double>(r.width()) / r.height(), cameras));
    return;
  }
  const int w = r.width() / 2, h = r.height() / 2;
  const auto& views = presetViews();
  for (int i = 0; i < 4; ++i) {
    const int x = (i % 2) * w, y = (i / 2) * h;
    r.draw(scene, presetCamera(views[i], box, static_cast<double>(w) / h), x, y, w, h);
  }
}

void annotate(RgbImage& img, const std::string& view, const PathColoring& coloring, bool has_path) {
  if (view == "grid") {
    const int w = img.width / 2, h = img.height / 2;
    for (int i = 0; i < 4; ++i) label(img, (i % 2) * w, (i / 2) * h, w, presetViews()[i]);
    for (int x = 0; x < img.width; ++x) img.set(x, h, 120, 120, 120);
    for (int y = 0; y < img.height; ++y) img.set(w, y, 120, 120, 120);
  } else {
    label(img, 0, 0, img.width, view);
  }
  if (has_path) drawPathLegend(img, coloring);
}

bool hasPath(const CellScene& cell) {
  for (const ScenePolyline& l : cell.scene().lines) {
    if (l.name == "path" && l.points_W.size() >= 2) return true;
  }
  return false;
}

}  // namespace

CellForRender loadCellForRender(const std::string& scenario_file) {
  Scenario s = loadScenario(scenario_file);
  RobotModel robot = loadUrdfRobot(s.cell.robot.urdf_file, scenarioUrdfOptions(s));
  if (s.cell.die.cad_file.empty()) {
    CellForRender c;
    c.scenario = std::move(s);
    c.robot = std::move(robot);
    c.die_note = "the scenario has no die";
    return c;
  }
  const DieModel die = importScenarioDie(s);
  std::vector<ToolPath> paths_W = planScenarioToolPaths(s, die);
  return prepareCellForRender(std::move(s), std::move(robot), die.mesh, std::move(paths_W));
}

CellForRender prepareCellForRender(Scenario scenario, RobotModel robot, TriangleMesh die_mesh_D,
                                   std::vector<ToolPath> paths_W) {
  CellForRender c;
  c.scenario = std::move(scenario);
  c.robot = std::move(robot);
  c.die_mesh_D = std::move(die_mesh_D);
  c.paths_W = std::move(paths_W);
  if (c.paths_W.empty()) c.die_note = "the die has no tool path";
  return c;
}

CellScene makeCellScene(const CellForRender& c, ColorBy by, const Eigen::VectorXd& q) {
  CellScene cell(c.scenario.cell, c.robot);
  if (c.die_mesh_D) cell.setDie(*c.die_mesh_D);
  if (!c.paths_W.empty()) {
    cell.setToolPaths(c.paths_W, Iso3::Identity(), pathColoring(c.scenario, by));
  }
  cell.setJoints(q.size() > 0 ? q : scenarioHome(c.scenario, c.robot.chain));
  return cell;
}

void parseSize(const std::string& text, const std::string& flag, bool even, int& width,
               int& height) {
  std::istringstream in(text);
  char x = 0;
  int w = 0, h = 0;
  if (!(in >> w >> x >> h) || x != 'x' || !in.eof() || w < 16 || h < 16 || w > 8192 || h > 8192) {
    throw InputError(flag + " '" + text + "': expected WIDTHxHEIGHT, 16 to 8192 pixels each");
  }
  if (even && (w % 2 || h % 2)) {
    throw InputError(flag + " '" + text + "': expected even sizes (H.264 video)");
  }
  width = w;
  height = h;
}

std::vector<std::string> parseList(const std::string& text, const std::string& flag,
                                   const std::vector<std::string>& allowed) {
  std::vector<std::string> items;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (std::find(allowed.begin(), allowed.end(), item) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(flag + ": unknown item '" + item + "' (expected " + list + ")");
    }
    if (std::find(items.begin(), items.end(), item) == items.end()) items.push_back(item);
  }
  if (items.empty()) throw InputError(flag + ": expected at least one item");
  return items;
}

PathColoring pathColoring(const Scenario& s, ColorBy by) {
  PathColoring c;
  c.by = by;
  const double band = std::max(s.process.force_tolerance_n, 1e-3);
  c.force_min_n = std::max(0.0, s.process.force_target_n - 2.0 * band);
  c.force_max_n = s.process.force_target_n + 2.0 * band;
  return c;
}

std::unique_ptr<GlRenderer> makeRenderer(int width, int height) {
  RendererOptions o;
  o.width = width;
  o.height = height;
  try {
    return std::make_unique<GlRenderer>(o);
  } catch (const RenderError& e) {
    throw InputError(std::string("this machine cannot render: ") + e.what());
  }
}

std::vector<std::string> viewNames(const Scenario& s) {
  std::vector<std::string> names = presetViews();
  names.push_back("grid");
  for (const CameraEntry& c : s.outputs.cameras) names.push_back(c.name);
  return names;
}

RenderedViews renderViews(GlRenderer& renderer, CellScene& cell,
                          const std::vector<std::string>& views, const PathColoring& coloring,
                          const std::vector<CameraEntry>& cameras, int repeats) {
  RenderedViews out;
  const Eigen::AlignedBox3d box = cell.bounds();
  const bool path = hasPath(cell);
  // A warm-up frame: the driver compiles its shaders on the first draw. Then each view is drawn
  // `repeats` times, so that one frame's time is a mean over several (a single frame on a shared
  // CPU is mostly noise).
  const int kRepeats = std::max(1, repeats);
  RgbImage image;
  drawView(renderer, cell, views.front(), box, cameras);
  renderer.read(image);
  double total_ms = 0.0;
  for (const std::string& view : views) {
    for (int k = 0; k < kRepeats; ++k) {
      const auto t0 = Clock::now();
      drawView(renderer, cell, view, box, cameras);
      renderer.read(image);
      total_ms += msSince(t0);
    }
    annotate(image, view, coloring, path);
    out.views.push_back(view);
    out.images.push_back(image);
  }
  out.ms_per_frame = total_ms / static_cast<double>(kRepeats * views.size());
  return out;
}

std::vector<std::string> writeViews(const RenderedViews& rendered, const fs::path& dir) {
  std::vector<std::string> files;
  for (std::size_t i = 0; i < rendered.views.size(); ++i) {
    const fs::path file = dir / (rendered.views[i] + ".png");
    writePng(file.string(), rendered.images[i]);
    files.push_back(file.string());
  }
  return files;
}

Motion trajectoryMotion(const Trajectory& trajectory, int point_count, double fps,
                        const std::vector<RunSample>& samples) {
  if (!(fps > 0.0)) throw std::invalid_argument("expected a positive frame rate");
  Motion m;
  m.point_count = point_count;
  if (trajectory.knots.empty()) return m;
  m.duration_s = trajectory.duration_s();
  // A size from a file (a trajectory.csv made by hand) checked before it becomes a loop.
  constexpr double kMaxFrames = 1e6;
  if (!(m.duration_s * fps < kMaxFrames)) {
    throw InputError("the trajectory lasts " + std::to_string(m.duration_s) + " s: at " +
                     std::to_string(fps) + " frames a second that is more than the limit of " +
                     "1,000,000 frames");
  }
  const int frames = static_cast<int>(std::floor(m.duration_s * fps)) + 1;
  m.frames.reserve(frames);
  Eigen::VectorXd q, qd;
  std::size_t hint = 1, s = 0;
  for (int f = 0; f < frames; ++f) {
    MotionFrame frame;
    frame.t_s = std::min(f / fps, m.duration_s);
    hint = sampleTrajectory(trajectory, frame.t_s, hint, q, qd);
    frame.q = q;
    const std::size_t k = std::min(hint, trajectory.knots.size() - 1);
    frame.point_index = std::max(0, trajectory.knots[k].global_point);
    while (s + 1 < samples.size() && samples[s + 1].t_s <= frame.t_s) ++s;
    if (!samples.empty() && samples[s].t_s <= frame.t_s) frame.force_n = samples[s].force_n;
    m.frames.push_back(std::move(frame));
  }
  return m;
}

VideoStats writeVideo(GlRenderer& renderer, CellScene& cell, const Motion& motion,
                      const std::string& view, const PathColoring& coloring, double fps,
                      const std::string& path, const std::vector<CameraEntry>& cameras) {
  const auto started = Clock::now();
  VideoStats stats;
  if (motion.frames.empty()) throw InputError(path + ": no frames to write");
  // One framing for the whole video: the cell over every frame of the motion.
  Eigen::AlignedBox3d box;
  for (std::size_t f = 0; f < motion.frames.size();
       f += std::max<std::size_t>(1, motion.frames.size() / 200)) {
    cell.setJoints(motion.frames[f].q);
    box.extend(cell.bounds());
  }
  const bool has_path = hasPath(cell);
  VideoWriter video(path, renderer.width(), renderer.height(), fps);
  RgbImage image;
  double render_ms = 0.0;
  for (const MotionFrame& f : motion.frames) {
    cell.setJoints(f.q);
    const auto t0 = Clock::now();
    drawView(renderer, cell, view, box, cameras);
    renderer.read(image);
    render_ms += msSince(t0);
    annotate(image, view, coloring, has_path);
    Caption caption;
    caption.t_s = f.t_s;
    caption.point_index = f.point_index;
    caption.point_count = motion.point_count;
    caption.force_n = f.force_n;
    drawCaption(image, caption);
    video.write(image);
  }
  video.finish();
  stats.frames = static_cast<int>(motion.frames.size());
  stats.duration_s = stats.frames / fps;
  stats.ms_per_frame = render_ms / stats.frames;
  stats.wall_s = msSince(started) / 1000.0;
  return stats;
}

}  // namespace props
