#pragma once
// A recorded physics run of tool paths: the trajectory (twin/core/trajectory.h) is followed in
// the Bullet cell (physics_cell.h) at a fixed substep, every substep recorded (force along the
// tool axis, lateral force, compression, commanded and actual TCP, contacts), and the recording
// validated pass by pass against the force band (twin/core/force_run.h).

#include <functional>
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
  // The arm must follow its command within this at the TCP, on every move, or the run fails
  // validation ("tracking", naming the joint that lagged most): a force measured with the arm
  // elsewhere than planned says nothing about the program.
  double max_tcp_error_m = 1e-3;
  // The die's exact surface in the world, for a ball tip's contact (not owned; null: the mesh).
  ContactSurface* exact_surface = nullptr;
  Eigen::VectorXd seed;  // the IK seed of the first point; empty: the middle of each range
  // Called now and then with the share of the substeps done (0 to 1); may be empty.
  std::function<void(double)> progress;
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
  // What the tip met: "exact surface" or "mesh"; substeps whose contact came from each (the
  // exact surface falls back to the mesh where it has no foot point, e.g. on a sharp edge).
  std::string contact_model = "mesh";
  long exact_contact_substeps = 0;
  long mesh_contact_substeps = 0;
  // Of the exact surface's answers, those from the near faces' mesh triangles: the ball on a
  // sharp edge, where no face has a foot inside its trim (ContactSurface::closest).
  long edge_contact_queries = 0;
  // Per arm joint: the largest |q_cmd - q| over the run and when.
  std::vector<double> joint_tracking_max_rad;
  std::vector<double> joint_tracking_max_t_s;
  std::vector<RunSample> samples;
  RunValidation validation;
};

// The trajectory (built once, by its own stage: see buildTrajectory) followed in the cell, die_W
// in the world frame; options.trajectory.default_feed_m_per_s and the knots' feeds set the contact
// breaking threshold (see contact_travel_substeps), options.press_depth_m is not used: the
// trajectory has its press depth built in (`press_depth_m` is recorded). Throws InputError for an
// unusable tool (see PhysicsCell).
RunRecord simulateTrajectory(const RobotModel& robot, const Workcell& cell,
                             const TriangleMesh& die_W, const Trajectory& trajectory,
                             double press_depth_m, double fastest_feed_m_per_s,
                             const SimulationOptions& options);

// The fastest feed of the paths (options' default for points whose feed is 0).
double fastestFeed(const std::vector<ToolPath>& paths, double default_feed_m_per_s);

// The trajectory built from paths_W and followed (simulateTrajectory): for tests and benchmarks
// that start from tool paths. paths_W and die_W in the world frame.
RunRecord simulateRun(const RobotModel& robot, const Workcell& cell, const TriangleMesh& die_W,
                      const std::vector<ToolPath>& paths_W, const SimulationOptions& options);

}  // namespace props
