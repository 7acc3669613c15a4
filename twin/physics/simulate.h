#pragma once
// A recorded physics run of tool paths: the trajectory (twin/core/trajectory.h) is followed in
// the Bullet cell (physics_cell.h) at a fixed substep, every substep recorded (force along the
// tool axis, lateral force, compression, commanded and actual TCP, contacts), and the recording
// validated pass by pass against the force band (twin/core/force_run.h).

#include <string>
#include <vector>

#include "twin/core/force_run.h"
#include "twin/core/mesh.h"
#include "twin/core/trajectory.h"
#include "twin/physics/physics_cell.h"

namespace props {

struct SimulationOptions {
  PhysicsOptions physics;
  TrajectoryOptions trajectory;
  // The press depth of polish points; negative: the compression that gives the target force,
  // (target - preload) / stiffness.
  double press_depth_m = -1.0;
  // The contact breaking threshold (PhysicsOptions::contact_distance_m) is raised to this many
  // substeps of the tip's travel at the paths' fastest feed: a sliding contact's point must not
  // be dropped every substep or two (flat plate at 1 kHz: contact lost at 50 and 100 mm/s with
  // 0.15 mm).
  double contact_travel_substeps = 4.0;
  ForceBand band;
  Eigen::VectorXd seed;  // the IK seed of the first point; empty: the middle of each range
};

struct RunRecord {
  bool ok = false;      // the trajectory was built and run (the arm follows at least one path)
  std::string failure;  // why not
  double substep_s = 0.0;
  double press_depth_m = 0.0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;  // trajectory, world and substeps, this process's wall clock
  double real_time_factor = 0.0;
  int knots = 0;
  int skipped_paths = 0;  // paths the arm cannot follow (failed segments "unreachable")
  std::vector<RunSample> samples;
  RunValidation validation;
};

// paths_W and die_W in the world frame. Throws InputError for an unusable tool (see PhysicsCell).
RunRecord simulateRun(const RobotModel& robot, const Workcell& cell, const TriangleMesh& die_W,
                      const std::vector<ToolPath>& paths_W, const SimulationOptions& options);

}  // namespace props
