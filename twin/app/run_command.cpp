// props run SCENARIO [--out DIR]: the main job. Load and validate the scenario, plan the tool
// paths, check the program for collisions, simulate it, render it and write the run folder; each
// later stage adds itself here.

#include <chrono>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>

#include <unistd.h>

#include "twin/app/collision_stage.h"
#include "twin/app/commands.h"
#include "twin/app/csv.h"
#include "twin/app/render_support.h"
#include "twin/app/report.h"
#include "twin/app/robot_options.h"
#include "twin/app/simulate_stage.h"
#include "twin/cad/die_model.h"
#include "twin/core/error.h"
#include "twin/db/database.h"
#include "twin/scenario/scenario_loader.h"

namespace props {
namespace fs = std::filesystem;
namespace {

struct RunArgs {
  std::string scenario;
  std::string out;
  std::string db = "results/props.db";
};

// The cell in the world frame at the robot's home (q = 0): where everything stands.
nlohmann::json cellJson(const Scenario& s, const RobotModel& robot) {
  Eigen::AlignedBox3d all;
  std::vector<Iso3> X_BL;
  robot.linkPoses(Eigen::VectorXd::Zero(robot.chain.dof()), X_BL);
  Eigen::AlignedBox3d robot_box;
  for (std::size_t i = 0; i < robot.links.size(); ++i) {
    for (const auto& piece : robot.links[i].collision_L.pieces) {
      robot_box.extend(piece.transformed(s.cell.robot.X_WB * X_BL[i]).bounds());
    }
  }
  all.extend(robot_box);
  nlohmann::json parts = nlohmann::json::array();
  for (const CellPart& p : s.cell.parts) {
    Eigen::AlignedBox3d box;
    for (const auto& piece : p.shape_P.pieces) box.extend(piece.transformed(p.X_WP).bounds());
    all.extend(box);
    parts.push_back({{"name", p.name},
                     {"bbox_m",
                      {box.min().x(), box.min().y(), box.min().z(), box.max().x(), box.max().y(),
                       box.max().z()}}});
  }
  auto bbox = [](const Eigen::AlignedBox3d& b) {
    return nlohmann::json{b.min().x(), b.min().y(), b.min().z(),
                          b.max().x(), b.max().y(), b.max().z()};
  };
  const Iso3 X_WF =
      s.cell.robot.X_WB * forwardKinematics(robot.chain, Eigen::VectorXd::Zero(robot.chain.dof()));
  return {{"robot_bbox_at_home_m", bbox(robot_box)},
          {"parts", parts},
          {"cell_bbox_m", bbox(all)},
          {"tcp_at_home_in_world", poseJson(X_WF * s.cell.tool.X_FT * s.cell.tool.X_TC)}};
}

// A fresh run folder that did not exist: results/runs/<scenario>-<UTC time>[-k].
fs::path runFolder(const Scenario& s, const std::string& out) {
  if (!out.empty()) return fs::path(out);
  if (!s.outputs.dir.empty()) return fs::path(s.outputs.dir);
  const fs::path base = fs::path("results") / "runs" / (s.name + "-" + utcStamp());
  fs::path dir = base;
  for (int k = 2; fs::exists(dir); ++k) dir = base.string() + "-" + std::to_string(k);
  return dir;
}

void runRun(const RunArgs& args) {
  const auto started = std::chrono::steady_clock::now();
  const Scenario s = loadScenario(args.scenario);
  const RobotModel robot = loadUrdfRobot(s.cell.robot.urdf_file, scenarioRobotOptions(s));
  // The die and its tool paths (world frame), before anything is written.
  const DieModel die = importScenarioDie(s);
  std::vector<ToolPath> paths = planToolPaths(die, toolPathOptions(s));
  std::vector<int> polished = s.process.faces;
  if (polished.empty()) {
    for (const DieFace& f : die.faces) polished.push_back(f.index);
  }
  const std::vector<double> coverage = faceCoverage(die, paths, polished, s.cell.tool.tip_radius_m);
  transformToolPaths(paths, s.cell.die.X_WD);
  const ToolPathStats path_stats = toolPathStats(paths);

  // Everything is checked before anything is written: the run folder must be new.
  const fs::path dir = runFolder(s, args.out);
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_empty(dir, ec)) {
    throw InputError(dir.string() + ": the run folder exists and is not empty");
  }

  // The task and its stages, each in one transaction: a failed stage rolls back, and a task
  // that does not reach the end stays marked as not complete.
  const fs::path db_path(args.db);
  if (db_path.has_parent_path()) fs::create_directories(db_path.parent_path(), ec);
  Database db(args.db);
  std::int64_t task = 0;
  {
    Database::Transaction t(db);
    task = db.createTask(s, utcStamp());
    t.commit();
  }
  nlohmann::json stages = nlohmann::json::array();
  try {
    {
      Database::Transaction t(db);
      db.storeRobot(task, robot);
      db.storeTool(task, s.cell.tool);
      const std::int64_t die_id = db.storeDie(task, s.cell.die);
      db.storeDieGeometry(die_id, die);
      t.commit();
      stages.push_back({{"name", "devices"}, {"status", "ok"}});
    }
    {
      Database::Transaction t(db);
      db.storeCell(task, s);
      t.commit();
      stages.push_back({{"name", "cell"}, {"status", "ok"}});
    }
    {
      Database::Transaction t(db);
      db.storeToolPaths(task, paths);
      t.commit();
      stages.push_back({{"name", "toolpaths"}, {"status", "ok"}});
    }
    // The collision stage: the physics stage's trajectory, configuration by configuration and
    // move by move, against the cell. A colliding program fails the stage and says so; the run
    // goes on, as it does for a run that fails validation.
    const CollisionStageResult collisions = checkRunCollisions(s, robot, die.mesh, paths);
    stages.push_back({{"name", "collision"},
                      {"status", collisions.status},
                      {"file", "collisions.json"},
                      {"configurations", collisions.configurations},
                      {"colliding_configurations", collisions.colliding_configurations},
                      {"moves", collisions.moves},
                      {"colliding_moves", collisions.colliding_moves}});
    if (collisions.status == "failed") {
      std::cerr << "props run: collision: " << collisions.colliding_configurations << " of "
                << collisions.configurations << " configurations and " << collisions.colliding_moves
                << " of " << collisions.moves
                << " moves between paths collide (see collisions.json)\n";
    }
    // The physics stage (twin/physics): the paths in Bullet at 1 kHz, the contact force
    // validated pass by pass; a run that fails validation is stored and marked not exportable.
    const RunRecord physics = simulateScenario(s, robot, die.mesh, paths, 1000.0);
    nlohmann::json physics_metrics = runMetricsJson(physics);
    {
      Database::Transaction t(db);
      physics_metrics["run_id"] =
          db.storeRun(task, physics.substep_s, physics.sim_time_s, physics.wall_time_s,
                      physics.samples, physics.validation, physics_metrics.dump());
      t.commit();
      stages.push_back(
          {{"name", "physics"}, {"status", physics.validation.validated ? "ok" : "not validated"}});
    }

    // What the run shows: the four views and, when the scenario asks, the video, rendered
    // before anything is written.
    CellForRender drawn;
    RenderedViews views;
    std::unique_ptr<GlRenderer> renderer;
    Motion motion;
    std::string video_note;
    if (s.outputs.images || s.outputs.video) {
      drawn = prepareCellForRender(s, robot, die.mesh, paths);
      renderer = makeRenderer(1280, 720);
    }
    if (s.outputs.images) {
      CellScene cell = makeCellScene(drawn, ColorBy::kKind);
      std::vector<std::string> names = presetViews();
      for (const CameraEntry& c : s.outputs.cameras) names.push_back(c.name);
      views =
          renderViews(*renderer, cell, names, pathColoring(s, ColorBy::kKind), s.outputs.cameras);
      stages.push_back({{"name", "images"},
                        {"status", "ok"},
                        {"views", views.views},
                        {"ms_per_frame", views.ms_per_frame},
                        {"note", drawn.die_note}});
    }
    if (s.outputs.video) {
      if (drawn.paths_W.empty()) {
        video_note = "no tool path to follow: " + drawn.die_note;
        stages.push_back({{"name", "video"}, {"status", "skipped"}, {"note", video_note}});
        std::cerr << "props run: video skipped: " << video_note << "\n";
      } else {
        motion = scenarioMotion(drawn, 30.0);
      }
    }

    nlohmann::json summary;
    summary["props_version"] = PROPS_VERSION;
    summary["task_id"] = task;
    summary["database"] = fs::absolute(db_path).lexically_normal().string();
    summary["scenario"] = scenarioJson(s, robot);
    summary["cell"] = cellJson(s, robot);
    summary["stages"] = stages;
    double min_cov = 1.0;
    for (double c : coverage) min_cov = std::min(min_cov, c);
    summary["die"] = {{"file", die.file},
                      {"format", die.format},
                      {"file_unit", die.file_unit},
                      {"faces", die.faces.size()},
                      {"area_m2", die.area_m2},
                      {"triangles", die.mesh.triangles.size()},
                      {"mesh_max_dev_m", die.mesh_max_dev_m}};
    summary["toolpaths"] = {{"file", "toolpath.csv"},
                            {"pattern", toString(s.process.pattern)},
                            {"faces", polished},
                            {"points", path_stats.points},
                            {"polish_points", path_stats.polish_points},
                            {"passes", path_stats.passes},
                            {"path_length_m", path_stats.length_m},
                            {"air_move_length_m", path_stats.air_length_m},
                            {"coverage_min_face", min_cov}};
    physics_metrics.erase("passes");  // in run.json
    summary["physics"] = physics_metrics;
    summary["physics"]["files"] = {"run.csv", "run.json"};
    summary["utc"] = utcStamp();
    summary["elapsed_s"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

    // The folder is filled beside its final name and renamed in whole.
    const fs::path staging = makeStagingFolder(dir);
    try {
      writeFileAtomically((staging / "toolpath.csv").string(), toolPathCsv(paths));
      writeFileAtomically((staging / "collisions.json").string(), collisions.report.dump(2) + "\n");
      writeRunFiles(staging.string(), physics, runMetricsJson(physics));
      if (s.outputs.images) writeViews(views, staging);
      if (!motion.frames.empty()) {
        CellScene cell = makeCellScene(drawn, ColorBy::kKind);
        const VideoStats v =
            writeVideo(*renderer, cell, motion, "iso", pathColoring(s, ColorBy::kKind), 30.0,
                       (staging / "video.mp4").string());
        summary["stages"].push_back({{"name", "video"},
                                     {"status", "ok"},
                                     {"frames", v.frames},
                                     {"duration_s", v.duration_s},
                                     {"wall_s", v.wall_s},
                                     {"ik_failures", v.ik_failures},
                                     {"branch_changes", v.branch_changes}});
      }
      writeFileAtomically((staging / "summary.json").string(), summary.dump(2) + "\n");
    } catch (...) {
      fs::remove_all(staging, ec);
      throw;
    }
    publishFolder(staging, dir);
    Database::Transaction t(db);
    db.finishTask(task, "complete", utcStamp(), dir.string());
    t.commit();
  } catch (...) {
    try {
      Database::Transaction t(db);
      db.finishTask(task, "failed", utcStamp(), "");
      t.commit();
    } catch (...) {
      // The task stays 'running': not complete either way.
    }
    throw;
  }
  std::cout << "props run: " << s.name << ": " << robot.name << " (" << robot.chain.dof()
            << " joints), " << s.cell.parts.size() << " parts, tool " << s.cell.tool.name << "\n";
  std::cout << "task " << task << " in " << args.db << "; wrote " << (dir / "summary.json").string()
            << "\n";
}

}  // namespace

void addRunCommand(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "Run a scenario: the whole job, into a run folder");
  cmd->add_option("SCENARIO", args->scenario, "The scenario file (.yaml)")->required();
  cmd->add_option(
      "--out", args->out,
      "Run folder (default: results/runs/<scenario>-<UTC time>/ under the current folder)");
  cmd->add_option("--db", args->db, "The database the task is stored in")->capture_default_str();
  cmd->callback([args] { runRun(*args); });
}

}  // namespace props
