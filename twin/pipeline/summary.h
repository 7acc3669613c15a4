#pragma once
// The run's JSON and CSV, made from the stages' typed results in one place: summary.json (the
// stages, the job, the cell), collisions.json, run.json (the physics metrics, also what
// `props simulate --json` prints) and run.csv.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "twin/pipeline/reports.h"
#include "twin/pipeline/run_context.h"

namespace props {

// The pass whose mean force is farthest from the target (null: no pass): how far a fault, or
// the die's own shape, moved the force.
const PassResult* largestPassShift(const RunValidation& v);

// The run's metrics as one JSON object (the keys of `props simulate --json`, run.json).
nlohmann::json runMetricsJson(const RunRecord& record);

// run.json back, what the plots need of it: the force band and the failed segments (path, pass,
// t_begin_s, t_end_s, samples, reason). Throws InputError naming the file.
RunValidation readRunJson(const std::string& path);

// Every sample as CSV (run.csv; the columns of `props db FILE export-csv TASK run_sample` but
// t_s first and the point both per path and over all paths).
std::string samplesCsv(const std::vector<RunSample>& samples);

nlohmann::json collisionsJson(const CollisionReport& report);

// The good path's figures (props plan --json, and the trajectory stage's entry in
// summary.json): points and their marks, coverage, runs, repairs and their times, the dense
// re-check, cycle and air time beside the fixed lift-and-move links.
nlohmann::json planJson(const GoodPathStats& stats, const std::vector<std::string>& failed_repairs);

// A stage in summary.json: name, status, trajectory_sha256 where it used the trajectory, note,
// wall_s and the fields of its report (StageReport::json).
nlohmann::json stageJson(const StageRecord& record);

// summary.json: the job, the cell, the stages and what each report adds
// (StageReport::addToSummary).
nlohmann::json summaryJson(const RunContext& ctx, double elapsed_s);

// A few lines for the terminal about the physics stage's run (task `task`, folder `dir`).
std::string physicsText(const PhysicsReport& physics, std::int64_t task,
                        const std::filesystem::path& dir);

}  // namespace props
