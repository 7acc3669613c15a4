#pragma once
// The run as a pipeline: the only place that knows the order of the stages. `props run` runs them
// all; `props simulate` the same with fewer (no collision check, no images, no video), into the
// same folder layout and database tables.
//
// Everything is loaded, planned and checked before anything is written (loadRunJob, then the
// run folder must be new). The task is created first and each stage writes the database in its
// own transaction; the folder is filled beside its final name and renamed whole when the last
// stage has run, so a failed run leaves no folder and a task that is not `complete`.

#include <memory>
#include <string>
#include <vector>

#include "twin/pipeline/run_context.h"

namespace props {

using StageList = std::vector<std::unique_ptr<Stage>>;

// devices, cell, toolpaths, trajectory, collision, physics, export, images, video.
StageList runStages();
// devices, cell, toolpaths, trajectory, physics.
StageList simulateStages();
// devices, cell, toolpaths, trajectory, collision, physics: every stage a metric comes from
// (props check, props replay), without the pictures.
StageList checkStages();

// Throws std::logic_error naming the first stage that needs a port (Stage::needs) no stage
// before it gives: an order that cannot work (runPipeline checks it before anything is written).
void checkStageOrder(const StageList& stages);

// The scenario's arm home on `chain` (armHome: robot.home, else the joints' mid-range). Throws
// InputError naming robot.home when it has the wrong length or leaves a joint's limits.
Eigen::VectorXd scenarioHome(const Scenario& scenario, const KinematicChain& chain);

// The scenario, its robot, its die (twin/cad) and its tool paths in the world frame. Throws
// InputError for bad input (naming the file) and for a scenario without a die.
RunJob loadRunJob(const std::string& scenario_file);

// The run folder: options.out, else the scenario's outputs.dir, else a new
// results/runs/<scenario>[-tag]-<UTC time>[-k] under the current folder.
std::filesystem::path runFolder(const Scenario& scenario, const RunOptions& options);

// Runs the stages on the job and publishes the run folder. Throws InputError for a run folder
// that exists and is not empty, or a database that cannot be written (nothing written then);
// an exception from a stage marks the task failed and removes the staging folder.
std::unique_ptr<RunContext> runPipeline(RunJob job, const RunOptions& options,
                                        const StageList& stages);

}  // namespace props
