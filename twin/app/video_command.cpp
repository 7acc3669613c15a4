// props video SCENARIO|RUN_DIR --out FILE.mp4 [--fps 30] [--size 1280x720] [--view iso]
// A video of the robot moving along the scenario's tool path (IK at each frame), or of a
// recorded run: RUN_DIR/summary.json names the scenario and RUN_DIR/trajectory.csv holds the
// recorded joints (header t_s,point,force_n,q1,...,qN). A caption strip shows time, path point
// and force.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "twin/app/commands.h"
#include "twin/app/csv.h"
#include "twin/app/render_support.h"
#include "twin/core/error.h"

namespace props {
namespace fs = std::filesystem;
namespace {

struct VideoArgs {
  std::string input;
  std::string out;
  double fps = 30.0;
  std::string size = "1280x720";
  std::string view = "iso";
};

// The scenario a run folder was made from (summary.json's scenario.file).
std::string runScenario(const fs::path& dir) {
  const fs::path summary = dir / "summary.json";
  std::ifstream in(summary);
  if (!in) throw InputError(summary.string() + ": no such file (not a run folder)");
  nlohmann::json j;
  try {
    in >> j;
    return j.at("scenario").at("file").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(summary.string() + ": expected scenario.file: " + e.what());
  }
}

// A recorded trajectory resampled at the frame rate: joints interpolated, force and path point
// of the last sample at or before each frame.
Motion recordedMotion(const fs::path& csv, int dof, int point_count, double fps) {
  std::vector<std::string> header = {"t_s", "point", "force_n"};
  for (const std::string& q : jointHeader(dof)) header.push_back(q);
  const std::vector<Eigen::VectorXd> rows = readNumericCsv(csv.string(), header);
  if (rows.empty()) throw InputError(csv.string() + ": no samples");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (!(rows[i][0] > rows[i - 1][0])) {
      throw InputError(csv.string() + ": sample " + std::to_string(i + 1) + ": t_s must increase");
    }
  }
  Motion m;
  m.point_count = point_count;
  m.duration_s = rows.back()[0] - rows.front()[0];
  const int frames = static_cast<int>(std::floor(m.duration_s * fps)) + 1;
  std::size_t k = 0;
  for (int f = 0; f < frames; ++f) {
    const double t = rows.front()[0] + std::min(f / fps, m.duration_s);
    while (k + 1 < rows.size() && rows[k + 1][0] <= t) ++k;
    const Eigen::VectorXd& a = rows[k];
    const Eigen::VectorXd& b = rows[std::min(k + 1, rows.size() - 1)];
    const double span = b[0] - a[0];
    const double s = span > 0.0 ? (t - a[0]) / span : 0.0;
    MotionFrame frame;
    frame.t_s = t - rows.front()[0];
    frame.q = a.tail(dof) + s * (b.tail(dof) - a.tail(dof));
    frame.point_index = static_cast<int>(a[1]);
    frame.force_n = a[2];
    m.frames.push_back(std::move(frame));
  }
  return m;
}

void runVideo(const VideoArgs& args) {
  int width = 0, height = 0;
  parseSize(args.size, "--size", true, width, height);
  if (!(args.fps > 0.0 && args.fps <= 240.0)) {
    throw InputError("--fps: expected a rate in (0, 240], got " + std::to_string(args.fps));
  }
  if (fs::path(args.out).extension() != ".mp4") {
    throw InputError("--out " + args.out + ": expected a .mp4 file");
  }

  const bool is_run = fs::is_directory(args.input);
  const CellForRender c = loadCellForRender(is_run ? runScenario(args.input) : args.input);
  const std::string view = parseList(args.view, "--view", viewNames(c.scenario)).front();
  CellScene cell = makeCellScene(c, ColorBy::kKind);
  const PathColoring coloring = pathColoring(c.scenario, ColorBy::kKind);
  int points = 0;
  for (const ToolPath& p : c.paths_W) points += static_cast<int>(p.points.size());

  const fs::path recorded = fs::path(args.input) / "trajectory.csv";
  const Motion motion = is_run && fs::exists(recorded)
                            ? recordedMotion(recorded, c.robot.chain.dof(), points, args.fps)
                            : scenarioMotion(c, args.fps);
  std::cerr << "props video: " << motion.frames.size() << " frames (" << motion.duration_s << " s)";
  if (motion.ik_failures > 0) std::cerr << ", IK failed at " << motion.ik_failures << " frames";
  if (motion.branch_changes > 0) {
    std::cerr << ", " << motion.branch_changes << " branch changes";
  }
  std::cerr << "\n";
  auto renderer = makeRenderer(width, height);
  const VideoStats stats = writeVideo(*renderer, cell, motion, view, coloring, args.fps, args.out,
                                      c.scenario.outputs.cameras);
  std::cout << "wrote " << args.out << ": " << stats.frames << " frames, " << stats.duration_s
            << " s of video in " << stats.wall_s << " s (render " << stats.ms_per_frame
            << " ms a frame, " << renderer->platform() << ": " << renderer->glRenderer() << ")";
  if (stats.ik_failures > 0) std::cout << "; IK failed at " << stats.ik_failures << " frames";
  std::cout << "\n";
}

}  // namespace

void addVideoCommand(CLI::App& app) {
  auto args = std::make_shared<VideoArgs>();
  CLI::App* cmd = app.add_subcommand("video", "A video of the run (offscreen, EGL, ffmpeg)");
  cmd->add_option("SCENARIO_OR_RUN_DIR", args->input, "A scenario file or a run folder")
      ->required();
  cmd->add_option("--out", args->out, "The video file (.mp4, H.264)")->required();
  cmd->add_option("--fps", args->fps, "Frames a second")->capture_default_str();
  cmd->add_option("--size", args->size, "Frame size WIDTHxHEIGHT (even)")->capture_default_str();
  cmd->add_option("--view", args->view, "iso, top, front, side, grid or a scenario camera")
      ->capture_default_str();
  cmd->callback([args] { runVideo(*args); });
}

}  // namespace props
