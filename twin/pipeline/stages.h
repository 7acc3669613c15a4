#pragma once
// The stages of a run, in the order the pipeline (pipeline.h) runs them. Each reads the run so
// far and returns its result with the report it owns (stage.h, reports.h).

#include <memory>

#include "planners/good_path.h"
#include "twin/core/trajectory.h"
#include "twin/pipeline/stage.h"

namespace props {

struct Scenario;

// The database: the devices (robot, tool, die and its geometry), the cell (parts, layout), the
// tool paths and their sequence; each in one transaction.
std::unique_ptr<Stage> makeDevicesStage();
std::unique_ptr<Stage> makeCellStage();
std::unique_ptr<Stage> makeToolPathsStage();

// The one trajectory (buildTrajectory) from the tool paths, written as trajectory.csv; failed
// when the arm can follow none of the paths.
std::unique_ptr<Stage> makeTrajectoryStage();
// Its configurations with collides(q) and its moves between paths with checkMotion
// (collisions.json); failed when any collides.
std::unique_ptr<Stage> makeCollisionStage();
// Followed in Bullet at the run's substep; the run stored with the task, run.samples and run.json
// in the folder; not_validated when the force leaves its band (the export gate).
std::unique_ptr<Stage> makePhysicsStage();
// The program in each of the scenario's outputs.export languages (export/<language>/, an
// `export` row each), when the run is validated (program_export.h); skipped otherwise.
std::unique_ptr<Stage> makeExportStage();
// The scenario's views at home and at moments of the trajectory.
std::unique_ptr<Stage> makeImagesStage();
// The trajectory as a video (video.mp4).
std::unique_ptr<Stage> makeVideoStage();

// The trajectory options of a scenario: its feed, and the press depth that gives its target force
// with its tool's compliance.
TrajectoryOptions trajectoryOptions(const Scenario& scenario);

// The good path's options of a scenario: its trajectory options, its planning section, its
// tool's tilt limit and approach height.
GoodPathOptions goodPathOptions(const Scenario& scenario);

struct RunJob;
class CellModel;
// The job's good path (from and back to the arm's home, jobHome) in the job's cell; with
// `baseline` also the fixed lift-and-move trajectory's figures, for comparison.
GoodPath jobGoodPath(const RunJob& job, const CellModel& cell, bool baseline = false);

// The arm's home: the scenario's robot.home (checked by loadRunJob), else the middle of each
// joint's range.
Eigen::VectorXd jobHome(const RunJob& job);
// The surface grid of the job's planned faces at `spacing`, in the world, each point marked
// (planners/good_path.h markGrid).
std::vector<PointRecord> jobGridMarks(const RunJob& job, const CellModel& cell, double spacing);
// The job's trajectory, as the trajectory stage builds it (the IK seeded at the home): the good
// path's, or with planning.good_path false the tool paths joined by lift-and-move links.
Trajectory jobTrajectory(const RunJob& job, const CellModel& cell);

}  // namespace props
