// props video SCENARIO|RUN_DIR --out FILE.mp4 [--fps 30] [--size 1280x720] [--view iso]
// A video of the run's trajectory: for a run folder, the knots of its trajectory.csv (the motion
// that was checked and simulated, never solved again) with the recorded force from run.samples;
// for a scenario, the trajectory the pipeline's trajectory stage builds. A caption strip shows
// time, path point and force.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "twin/app/commands.h"
#include "twin/core/error.h"
#include "twin/core/sha256.h"
#include "twin/db/sample_codec.h"
#include "twin/pipeline/cell_model.h"
#include "twin/pipeline/pipeline.h"
#include "twin/pipeline/render_support.h"
#include "twin/pipeline/stages.h"
#include "twin/pipeline/trajectory_file.h"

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

std::string fileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(p.string() + ": no such file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The scenario a run folder was made from (summary.json's scenario.file).
std::string runScenario(const fs::path& dir) {
  const fs::path summary = dir / "summary.json";
  if (!fs::exists(summary))
    throw InputError(summary.string() + ": no such file (not a run folder)");
  try {
    return nlohmann::json::parse(fileBytes(summary)).at("scenario").at("file").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(summary.string() + ": expected scenario.file: " + e.what());
  }
}

// The motion to draw and the identity of its trajectory.
struct Source {
  CellForRender cell;
  Trajectory trajectory;
  std::string sha256;  // of trajectory.csv (a run folder) or of what it would be (a scenario)
  std::vector<RunSample> samples;
  std::string where;  // trajectory.csv or the scenario file, for messages
};

Source runSource(const fs::path& dir) {
  Source s{loadCellForRender(runScenario(dir)), {}, {}, {}, {}};
  const fs::path csv = dir / "trajectory.csv";
  s.where = csv.string();
  if (!fs::exists(csv))
    throw InputError(csv.string() + ": no such file (the run has no trajectory)");
  s.trajectory = readTrajectoryCsv(csv.string(), s.cell.robot.chain.dof());
  s.sha256 = sha256Hex(fileBytes(csv));
  if (fs::exists(dir / "run.samples")) s.samples = readSampleFile((dir / "run.samples").string());
  return s;
}

Source scenarioSource(const std::string& file) {
  RunJob job = loadRunJob(file);
  Source s;
  s.where = file;
  s.trajectory = jobTrajectory(job, CellModel(job));
  if (!s.trajectory.ok) throw InputError(file + ": no trajectory: " + s.trajectory.failure);
  s.sha256 = sha256Hex(trajectoryCsv(s.trajectory, job.robot.chain.dof()));
  s.cell = prepareCellForRender(job.scenario, job.robot, job.die.mesh, job.paths_W);
  return s;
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
  const Source src =
      fs::is_directory(args.input) ? runSource(args.input) : scenarioSource(args.input);
  const CellForRender& c = src.cell;
  const std::string view = parseList(args.view, "--view", viewNames(c.scenario)).front();
  CellScene cell = makeCellScene(c, ColorBy::kKind);
  const PathColoring coloring = pathColoring(c.scenario, ColorBy::kKind);
  int points = 0;
  for (const ToolPath& p : c.paths_W) points += static_cast<int>(p.points.size());
  Motion motion;
  try {
    motion = trajectoryMotion(src.trajectory, points, args.fps, src.samples);
  } catch (const InputError& e) {
    throw InputError(src.where + ": " + e.what());
  }
  std::cerr << "props video: " << motion.frames.size() << " frames (" << motion.duration_s
            << " s) of trajectory " << src.sha256 << " (" << src.trajectory.knots.size()
            << " knots)\n";
  auto renderer = makeRenderer(width, height);
  const VideoStats stats = writeVideo(*renderer, cell, motion, view, coloring, args.fps, args.out,
                                      c.scenario.outputs.cameras);
  std::cout << "wrote " << args.out << ": " << stats.frames << " frames, " << stats.duration_s
            << " s of video in " << stats.wall_s << " s (render " << stats.ms_per_frame
            << " ms a frame, " << renderer->platform() << ": " << renderer->glRenderer()
            << "); trajectory_sha256 " << src.sha256 << "\n";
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
