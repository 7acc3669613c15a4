#pragma once
// What the stages of one run share: the job (scenario, robot, die, tool paths), where it is
// written (the staging folder, the database and its task), the one trajectory every stage after
// it follows, and each stage's record with the report it owns.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "twin/core/die.h"
#include "twin/core/robot.h"
#include "twin/core/scenario.h"
#include "twin/core/tool_path.h"
#include "twin/core/trajectory.h"
#include "twin/db/database.h"
#include "twin/pipeline/cell_model.h"
#include "twin/pipeline/progress.h"
#include "twin/pipeline/stage.h"

namespace props {

class Database;

struct RunOptions {
  std::string out;  // the run folder; empty: the scenario's outputs.dir, else results/runs/...
  std::string db = "results/props.db";
  std::string folder_tag;      // results/runs/<scenario>[-tag]-<UTC time>
  double substep_hz = 1000.0;  // physics
  bool write_csv = false;      // run.csv beside run.samples
  bool progress = true;        // the progress line on a terminal (off: --json, --quiet)
};

// The job as loaded and planned, before anything is written.
struct RunJob {
  Scenario scenario;
  RobotModel robot;
  DieModel die;
  std::vector<ToolPath> paths_D;  // as planned, in the die frame
  std::vector<ToolPath> paths_W;  // the same in the world frame (X_WD paths_D)
  std::vector<int> polished;      // the faces the paths are planned on
  std::vector<double> coverage;   // per polished face
  ToolPathStats path_stats;
  // The tilt cone (process.max_tool_tilt): its axis in the die frame and where it came from
  // (ToolPathOptions::tilt_axis_from); max_tilt_rad 0: no cone.
  double max_tilt_rad = 0.0;
  Vec3 tilt_axis_D = -Vec3::UnitZ();
  std::string tilt_axis_from;
  // The robot the physics twin moves, when it is not `robot` (physics.robot_urdf: the real
  // cell's robot, the program being planned with a model of it).
  std::optional<RobotModel> physics_robot;
  // The calibration the run is planned with (scenario key calibration), stored with the task and
  // named by its exports.
  std::optional<CalibrationRow> calibration;
};

struct RunContext {
  RunJob job;
  RunOptions options;
  std::filesystem::path dir;      // the run folder it will be published as
  std::filesystem::path staging;  // filled here, renamed to `dir` when the run is complete
  Database* db = nullptr;
  std::int64_t task = 0;
  Progress* progress = nullptr;

  // What the run can be replayed from (replay.h): the input files with their sha256 and the
  // scenario file's text, taken when the run starts.
  std::vector<InputFileRow> inputs;
  std::string scenario_text;

  // The cell's collision models, built once for the run (runPipeline) and shared by its stages.
  std::unique_ptr<CellModel> cell;

  // The one trajectory: built by the trajectory stage, followed by every stage after it.
  std::optional<Trajectory> trajectory;
  std::string trajectory_sha256;  // of trajectory.csv, byte for byte

  // The stages as they ran, each with the report it owns.
  std::vector<StageRecord> records;

  // The trajectory when it was built and can be followed; null otherwise.
  const Trajectory* followable() const {
    return trajectory && trajectory->ok ? &*trajectory : nullptr;
  }

  // The last report of type R a stage gave (null: no stage that ran gave one).
  template <class R>
  const R* report() const {
    for (auto it = records.rbegin(); it != records.rend(); ++it) {
      if (const auto* r = dynamic_cast<const R*>(it->report.get())) return r;
    }
    return nullptr;
  }
};

}  // namespace props
