#pragma once
// The physics stage, shared by `props simulate` and `props run`: the die mesh and tool paths
// (die frame) moved into the world by the scenario's die pose, the recorded run, its validation,
// run.csv and run.json in the run folder and the run stored with a task in the database.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "twin/core/mesh.h"
#include "twin/core/robot.h"
#include "twin/core/scenario.h"
#include "twin/core/tool_path.h"
#include "twin/physics/simulate.h"

namespace props {

struct SimulateStageOptions {
  double substep_hz = 1000.0;
  std::string out;  // run folder; empty: results/runs/<scenario>-sim-<UTC time>/
  std::string db = "results/props.db";
};

struct SimulateStageResult {
  RunRecord record;
  nlohmann::json metrics;  // what --json prints
  std::string run_dir;
  std::int64_t task = 0, run = 0;
  bool validated = false;
};

// Throws InputError for a path the arm cannot follow (naming the path and point), an unusable
// tool, a run folder that exists and is not empty, or a database that cannot be written; nothing
// is written then.
SimulateStageResult runSimulateStage(const Scenario& s, const RobotModel& robot,
                                     const TriangleMesh& die_mesh_D,
                                     const std::vector<ToolPath>& paths_D,
                                     const SimulateStageOptions& options);

// The run alone: the die mesh (die frame) placed by the scenario's die pose, the paths already in
// the world frame, at `substep_hz`. Throws InputError when the arm can follow none of the paths.
RunRecord simulateScenario(const Scenario& s, const RobotModel& robot,
                           const TriangleMesh& die_mesh_D, const std::vector<ToolPath>& paths_W,
                           double substep_hz);

// run.csv (every sample) and run.json (the metrics) into `folder`.
void writeRunFiles(const std::string& folder, const RunRecord& record,
                   const nlohmann::json& metrics);

// The run's metrics as one JSON object (the keys of `props simulate --json`).
nlohmann::json runMetricsJson(const RunRecord& record);

// A few lines for the terminal.
std::string simulateText(const SimulateStageResult& result);

}  // namespace props
