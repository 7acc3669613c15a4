#include "twin/pipeline/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "twin/cad/die_model.h"
#include "twin/core/error.h"
#include "twin/core/file_name.h"
#include "twin/core/input_file.h"
#include "twin/core/tool_mount.h"
#include "twin/db/database.h"
#include "twin/files/atomic_file.h"
#include "twin/files/csv.h"
#include "twin/pipeline/calibration_reports.h"
#include "twin/pipeline/metrics.h"
#include "twin/pipeline/replay.h"
#include "twin/pipeline/report.h"
#include "twin/pipeline/run_report.h"
#include "twin/pipeline/stages.h"
#include "twin/pipeline/summary.h"
#include "twin/scenario/scenario_loader.h"
#include "twin/urdf/urdf_loader.h"

namespace props {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The stage's metrics stored with the task in one transaction, as soon as it ends: the export
// stage (and a later `props export`) reads the gate's evidence from them.
void storeStageMetrics(const StageRecord& rec, RunContext& ctx) {
  if (!rec.report) return;
  std::vector<std::pair<std::string, std::string>> rows;
  for (const Metric& m : rec.report->metrics()) rows.emplace_back(m.name, m.value.dump());
  if (rows.empty()) return;
  Database::Transaction t(*ctx.db);
  ctx.db->storeMetrics(ctx.task, rows);
  t.commit();
}

// Runs one stage and records it: its outcome, its report, its time and the trajectory it
// followed; the trajectory stage's trajectory becomes the run's.
void runStage(Stage& stage, RunContext& ctx) {
  const auto started = Clock::now();
  if (ctx.progress) ctx.progress->update(stage.name(), 0.0);
  StageResult result;
  try {
    result = stage.run(ctx);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // An internal error names the stage and the input it ran on.
    throw std::runtime_error(std::string("stage ") + stage.name() + " of " + ctx.job.scenario.file +
                             ": " + e.what());
  }
  if (result.trajectory) {
    ctx.trajectory = std::move(result.trajectory);
    ctx.trajectory_sha256 = result.trajectory_sha256;
  }
  StageRecord rec;
  rec.name = stage.name();
  rec.outcome = std::move(result.outcome);
  rec.report = std::move(result.report);
  rec.wall_s = secondsSince(started);
  const bool ran = rec.outcome.status != StageStatus::kSkipped;
  if (stage.usesTrajectory() && ran && ctx.followable()) {
    rec.trajectory_sha256 = ctx.trajectory_sha256;
  }
  storeStageMetrics(rec, ctx);
  ctx.records.push_back(std::move(rec));
  if (ctx.records.back().outcome.status == StageStatus::kFailed && ctx.progress)
    ctx.progress->clear();
}

// The files every run folder has, and the folder published.
void finishFolder(RunContext& ctx, double elapsed_s) {
  writeFileAtomically((ctx.staging / "toolpath.csv").string(), toolPathCsv(ctx.job.paths_W));
  writeFileAtomically((ctx.staging / "summary.json").string(),
                      summaryJson(ctx, elapsed_s).dump(2) + "\n");
  // What props replay and props check read back (replay.h, metrics.h).
  const std::vector<Metric> metrics = runMetrics(ctx);
  writeFileAtomically((ctx.staging / "metrics.json").string(),
                      metricsFileJson(ctx.job.scenario.name, metrics).dump(2) + "\n");
  writeFileAtomically((ctx.staging / "inputs.json").string(),
                      inputsJson(ctx.job.scenario.file, ctx.inputs).dump(2) + "\n");
  writeFileAtomically((ctx.staging / "scenario.yaml").string(), ctx.scenario_text);
  writeRunReport(ctx, metrics);
  // A folder named by the program (no --out, no outputs.dir) that another run took meanwhile:
  // the next free name, -2, -3, ...
  const bool named_here = ctx.options.out.empty() && ctx.job.scenario.outputs.dir.empty();
  if (!named_here) {
    publishFolder(ctx.staging, ctx.dir);
    return;
  }
  const fs::path base = ctx.dir;
  for (int k = 2; !tryPublishFolder(ctx.staging, ctx.dir); ++k) {
    if (k > 1000) publishFolder(ctx.staging, ctx.dir);  // gives up: removes staging, throws
    ctx.dir = base.string() + "-" + std::to_string(k);
  }
}

// Staging folders of runs killed before they published (".<name>.partial<pid>" beside the run
// folders) older than a day: removed, so that killed runs leave nothing for long.
void removeStaleStaging(const fs::path& dir) {
  std::error_code ec;
  const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  const auto day_ago = fs::file_time_type::clock::now() - std::chrono::hours(24);
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() < 2 || name[0] != '.' || name.find(".partial") == std::string::npos) continue;
    if (it->is_directory(ec) && it->last_write_time(ec) < day_ago) fs::remove_all(it->path(), ec);
  }
}

void createTask(RunContext& ctx) {
  Database::Transaction t(*ctx.db);
  ctx.task = ctx.db->createTask(ctx.job.scenario, utcStamp());
  ctx.db->storeInputs(ctx.task, PROPS_VERSION, ctx.scenario_text, ctx.inputs);
  t.commit();
}

void finishTask(RunContext& ctx, const char* status, const std::string& dir,
                const std::string& error = "") {
  Database::Transaction t(*ctx.db);
  ctx.db->finishTask(ctx.task, status, utcStamp(), dir, error);
  t.commit();
}

}  // namespace

void checkStageOrder(const StageList& stages) {
  std::vector<Port> given;
  for (const auto& stage : stages) {
    for (const Port need : stage->needs()) {
      if (std::find(given.begin(), given.end(), need) == given.end()) {
        throw std::logic_error(std::string("the stage ") + stage->name() + " needs " +
                               toString(need) + ", which no stage before it gives");
      }
    }
    for (const Port give : stage->gives()) given.push_back(give);
  }
}

StageList runStages() {
  StageList s = checkStages();
  s.push_back(makeExportStage());
  s.push_back(makeImagesStage());
  s.push_back(makeVideoStage());
  return s;
}

StageList simulateStages() {
  StageList s;
  s.push_back(makeDevicesStage());
  s.push_back(makeCellStage());
  s.push_back(makeToolPathsStage());
  s.push_back(makeTrajectoryStage());
  s.push_back(makePhysicsStage());
  return s;
}

StageList checkStages() {
  StageList s;
  s.push_back(makeDevicesStage());
  s.push_back(makeCellStage());
  s.push_back(makeToolPathsStage());
  s.push_back(makeTrajectoryStage());
  s.push_back(makeCollisionStage());
  s.push_back(makePhysicsStage());
  return s;
}

namespace {

// calibration: {robot, die}: the calibrated URDF takes robot.urdf's place and the registered
// die pose (base frame, placed by the robot's pose) die.pose's; both printed.
void applyCalibration(const std::string& scenario_file, RunJob& job) {
  Scenario& s = job.scenario;
  if (!s.calibration.any()) return;
  std::optional<RobotCalibrationFile> robot;
  std::optional<DieRegistrationFile> die;
  if (!s.calibration.robot_report.empty()) {
    robot = readRobotCalibrationFile(s.calibration.robot_report);
    std::cerr << "props: " << scenario_file << ": the robot is the calibrated " << robot->urdf
              << " (" << robot->identified << " parameters, rms " << robot->rms_after_mm
              << " mm), not " << s.cell.robot.urdf_file << "\n";
    s.cell.robot.urdf_file = robot->urdf;
  }
  if (!s.calibration.die_report.empty()) {
    die = readDieRegistrationFile(s.calibration.die_report);
    if (s.cell.die.cad_file.empty() ||
        fileSha256(s.cell.die.cad_file, "die file") != die->die_sha256) {
      throw InputError(scenario_file + ": key 'calibration.die': " + die->report +
                       " registered another die than die.file (" + s.cell.die.cad_file + ")");
    }
    s.cell.die.X_WD = s.cell.robot.X_WB * die->X_BD;
    std::cerr << "props: " << scenario_file << ": the die stands where it was registered ("
              << die->points << " points, rms " << die->rms_mm << " mm), not at die.pose\n";
  }
  job.calibration = calibrationRow(robot ? &*robot : nullptr, die ? &*die : nullptr);
}

}  // namespace

Eigen::VectorXd scenarioHome(const Scenario& s, const KinematicChain& chain) {
  // robot.home: one value per joint of the chain, inside the joint limits.
  const std::vector<double>& home = s.cell.robot.home;
  if (!home.empty()) {
    if (home.size() != static_cast<std::size_t>(chain.dof())) {
      throw InputError(s.file + ": key 'robot.home': expected " + std::to_string(chain.dof()) +
                       " joint values (the chain " + chain.base_link + " to " + chain.tip_link +
                       "), got " + std::to_string(home.size()));
    }
    for (int j = 0; j < chain.dof(); ++j) {
      const JointLimits& l = chain.joints[j].limits;
      if (!std::isfinite(home[j]) ||
          (l.bounded && !(home[j] >= l.lower - 1e-9 && home[j] <= l.upper + 1e-9))) {
        std::ostringstream e;
        e << s.file << ": key 'robot.home': joint " << chain.joints[j].name << " at "
          << home[j] * 180.0 / M_PI << " deg is outside its limits [" << l.lower * 180.0 / M_PI
          << ", " << l.upper * 180.0 / M_PI << "] deg";
        throw InputError(e.str());
      }
    }
  }
  return armHome(chain, home);
}

RunJob loadRunJob(const std::string& scenario_file) {
  RunJob job;
  job.scenario = loadScenario(scenario_file);
  applyCalibration(scenario_file, job);
  const Scenario& s = job.scenario;
  job.robot = loadUrdfRobot(s.cell.robot.urdf_file, scenarioUrdfOptions(s));
  if (!s.physics.robot_urdf.empty()) {
    // The simulated world's robot must take the same joint readings as the planned one.
    RobotModel sim = loadUrdfRobot(s.physics.robot_urdf, scenarioUrdfOptions(s));
    bool same = sim.chain.dof() == job.robot.chain.dof();
    for (int k = 0; same && k < sim.chain.dof(); ++k) {
      same = sim.chain.joints[k].name == job.robot.chain.joints[k].name &&
             sim.chain.joints[k].type == job.robot.chain.joints[k].type;
    }
    if (!same) {
      throw InputError(scenario_file + ": key 'physics.robot_urdf': " + s.physics.robot_urdf +
                       " is not the planned robot's chain (its joints " + sim.chain.base_link +
                       " to " + sim.chain.tip_link + " differ)");
    }
    job.physics_robot = std::move(sim);
  }
  scenarioHome(s, job.robot.chain);  // robot.home checked before anything runs
  const KinematicChain& chain = job.robot.chain;
  const std::vector<double>& ppd = s.cell.robot.inform_pulses_per_deg;
  if (!ppd.empty() && ppd.size() != static_cast<std::size_t>(chain.dof())) {
    throw InputError(scenario_file + ": key 'robot.export.inform_pulses_per_deg': expected " +
                     std::to_string(chain.dof()) + " values (one per joint of the chain " +
                     chain.base_link + " to " + chain.tip_link + "), got " +
                     std::to_string(ppd.size()));
  }
  const std::string mount = toolMountWarning(job.robot, s.cell.tool);
  if (!mount.empty()) std::cerr << "props: warning: " << scenario_file << ": " << mount << "\n";
  if (s.cell.die.cad_file.empty()) throw InputError(scenario_file + ": the scenario has no die");
  job.die = importScenarioDie(s);
  for (const std::string& w : job.die.import_warnings) {
    std::cerr << "props: warning: " << job.die.file << ": " << w << "\n";
  }
  const ToolPathOptions path_options = toolPathOptions(s, job.die);
  job.max_tilt_rad = path_options.max_tilt_rad;
  job.tilt_axis_D = path_options.tilt_axis;
  job.tilt_axis_from = path_options.tilt_axis_from;
  // The cone about the die's -z because the faces point every way: worth a word (a closed solid
  // polished whole; give process.approach_axis).
  if (path_options.tilt_axis_fallback) {
    std::cerr << "props: warning: " << scenario_file << ": the tilt cone's axis is "
              << path_options.tilt_axis_from << "; process.approach_axis sets it\n";
  }
  job.paths_D = planToolPaths(job.die, path_options);
  job.polished = s.process.faces;
  if (job.polished.empty()) {
    for (const DieFace& f : job.die.faces) job.polished.push_back(f.index);
  }
  job.coverage = faceCoverage(job.die, job.paths_D, job.polished, s.cell.tool.tip_radius_m);
  job.paths_W = toolPathsInWorld(job.paths_D, s.cell.die.X_WD);
  job.path_stats = toolPathStats(job.paths_W);
  // A fault's bump at a polish point: one the paths have, checked before anything runs.
  if (s.physics.bump) {
    if (!job.die.shape || s.cell.tool.tip_shape != TipShape::kSphere) {
      throw InputError(scenario_file +
                       ": key 'physics.bump': a bump needs a ball tip on a die with exact "
                       "surfaces (IGES or STEP)");
    }
    std::size_t points = 0;
    for (const ToolPath& path : job.paths_W) points += path.points.size();
    if (s.physics.bump_point >= 0 && static_cast<std::size_t>(s.physics.bump_point) >= points) {
      throw InputError(scenario_file + ": key 'physics.bump.point': the tool paths have " +
                       std::to_string(points) + " points (seq 0 to " + std::to_string(points - 1) +
                       " in toolpath.csv), not " + std::to_string(s.physics.bump_point));
    }
  }
  return job;
}

fs::path runFolder(const Scenario& s, const RunOptions& o) {
  if (!o.out.empty()) return fs::path(o.out);
  if (!s.outputs.dir.empty()) return fs::path(s.outputs.dir);
  // The scenario loader allows only such names; a job made in code is held to the same.
  if (!isSafeFileName(s.name)) {
    throw InputError(s.file + ": scenario name '" + safeFileNameFrom(s.name) +
                     "...': " + safeFileNameRule());
  }
  const std::string tag = o.folder_tag.empty() ? "" : "-" + o.folder_tag;
  const fs::path base = fs::path("results") / "runs" / (s.name + tag + "-" + utcStamp());
  fs::path dir = base;
  for (int k = 2; fs::exists(dir); ++k) dir = base.string() + "-" + std::to_string(k);
  return dir;
}

std::unique_ptr<RunContext> runPipeline(RunJob job, const RunOptions& options,
                                        const StageList& stages) {
  const auto started = Clock::now();
  checkStageOrder(stages);
  auto ctx = std::make_unique<RunContext>();
  ctx->job = std::move(job);
  ctx->cell = std::make_unique<CellModel>(ctx->job);
  ctx->options = options;
  ctx->dir = runFolder(ctx->job.scenario, options);
  std::error_code ec;
  if (fs::exists(ctx->dir, ec) && !fs::is_empty(ctx->dir, ec)) {
    throw InputError(ctx->dir.string() + ": the run folder exists and is not empty");
  }
  const fs::path db_path(options.db);
  if (db_path.has_parent_path()) fs::create_directories(db_path.parent_path(), ec);
  ctx->inputs = jobInputs(ctx->job);
  if (!ctx->inputs.empty() && ctx->inputs.front().role == "scenario") {
    ctx->scenario_text = readInputFile(ctx->inputs.front().file, "scenario file");
  }
  Database db(options.db);
  ctx->db = &db;
  Progress progress(options.progress);
  ctx->progress = &progress;
  createTask(*ctx);
  std::string at = "the run folder";  // where it failed, for the task's error
  try {
    ctx->staging = makeStagingFolder(ctx->dir);
    removeStaleStaging(ctx->dir);
    try {
      for (const auto& stage : stages) {
        at = std::string("stage ") + stage->name();
        runStage(*stage, *ctx);
      }
      at = "the run folder";
      finishFolder(*ctx, secondsSince(started));
    } catch (...) {
      fs::remove_all(ctx->staging, ec);
      throw;
    }
    finishTask(*ctx, "complete", fs::absolute(ctx->dir).lexically_normal().string());
  } catch (const std::exception& e) {
    try {
      finishTask(*ctx, "failed", "", at + ": " + e.what());
    } catch (...) {
      // The task stays 'running': not complete either way.
    }
    throw;
  } catch (...) {
    try {
      finishTask(*ctx, "failed", "", at + ": an unknown error");
    } catch (...) {
    }
    throw;
  }
  progress.clear();
  ctx->db = nullptr;
  ctx->progress = nullptr;
  return ctx;
}

}  // namespace props
