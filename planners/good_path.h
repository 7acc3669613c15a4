#pragma once
// The good path (the paper's section 3.2, Fig. 11): every polish point marked free (0),
// colliding at every orientation tried (1) or unreachable (2); along each path one orientation
// per free point chosen so that the arm moves least (a ladder graph over the orientation
// samples, solved by dynamic programming); the path cut where a stretch is not free, and the runs
// of free points polished in the paths' order; every move that is not polishing planned in joint
// space (the straight move when it is free, else OMPL, joint_planner.h); the result densely
// re-checked (every 1 mm of TCP motion and every 0.01 rad of joint motion). Points that the
// re-check finds colliding are marked 1 and the plan is made again (a few rounds at most).

#include <string>
#include <vector>

#include "planners/air_moves.h"
#include "planners/joint_planner.h"
#include "twin/collision/cell_collision.h"
#include "twin/core/die.h"
#include "twin/core/tool_path.h"
#include "twin/core/trajectory.h"
#include "twin/core/workcell.h"

namespace props {

enum class PointMark : int { kFree = 0, kColliding = 1, kUnreachable = 2 };

struct GoodPathOptions {
  TrajectoryOptions trajectory;  // press depth, feeds, speed and acceleration limits
  RepairOptions repair;
  // The orientations tried at a point whose planned axis collides: the axis tilted from the
  // surface normal by up to max_tilt_rad, on `tilt_rings` rings of `azimuths` directions each,
  // nearest the planned axis first; the roll about the axis is free (the tool is axisymmetric).
  double max_tilt_rad = 0.5;
  int tilt_rings = 3;
  int azimuths = 8;
  double tilt_cost_per_rad = 0.05;  // the ladder's price of leaving the planned axis (rad/rad)
  double dense_step_m = 1e-3;       // the final re-check's spacing in TCP motion
  double dense_step_rad = 0.01;     // and in joint motion
  int max_rounds = 3;
  double approach_height_m = 0.02;  // a run starts and ends this far back along its axis
  double lift_m = 0.1;              // the short lift between runs, above the higher end
  double air_clearance_m = 0.002;   // the least room around the arm at a run's approach and retract
  bool baseline = false;            // also build the fixed lift-and-move trajectory, for comparison
};

// One polish point of the planned paths.
struct PointRecord {
  int path = -1, point = -1, global_point = -1;  // in the planned paths (world frame)
  int face = -1, pass = 0;
  Vec3 p_W = Vec3::Zero();
  PointMark mark = PointMark::kFree;
  std::string reason;                      // colliding: the pairs; unreachable: the IK status
  IkStatus ik_status = IkStatus::kSolved;  // unreachable: the first failing attempt's status
  Vec3 axis_W = Vec3::Zero();              // free: the orientation chosen
  double tilt_rad = 0.0;                   // free: how far it leans from the planned axis
  Eigen::VectorXd q;                       // free: the configuration marked
  bool polished = false;                   // in the final trajectory
};

// The good path's figures; its moves in the air's (links, repairs...) are AirMoveStats'.
struct GoodPathStats : AirMoveStats {
  long points = 0, free = 0, colliding = 0, unreachable = 0;
  long tilted = 0;  // free points worked off their planned axis
  long polished = 0;
  int runs = 0;
  // Runs cut inside a stretch of free points: no orientation follows within the largest joint
  // step, or the joint-space step between the chosen ones collides.
  long cuts_jump = 0, cuts_motion = 0;
  long final_checked_configurations = 0, final_colliding_configurations = 0;
  double cycle_time_s = 0.0, air_time_s = 0.0;
  double baseline_cycle_time_s = 0.0, baseline_air_time_s = 0.0;  // the fixed lift-and-move links
  long baseline_checked_configurations = 0, baseline_colliding_configurations = 0;  // re-checked
  bool baseline_ok = false;
  bool baseline_planned = false;  // the baseline was built (GoodPathOptions::baseline)
  double plan_time_s = 0.0;
  int rounds = 0;
};

struct GoodPath {
  Trajectory trajectory;  // the one trajectory: what collision, physics, render and export use
  std::vector<ToolPath> runs_W;  // what it follows: one tool path per run
  std::vector<int> run_source;   // per run: the planned path it was cut from
  std::vector<PointRecord> points;
  GoodPathStats stats;
  std::vector<std::string> failed_repairs;  // the moves no planner found, named
};

// Plans the good path for tool paths in the world frame, the arm starting and ending at `home`.
// `polish` checks the configurations that polish (the tip's contact with the die excluded);
// `air` every move in the air, the runs' approach and retract points and the moves between runs
// (built with CellCollisionOptions::tip_against_die, so the tip may not dip into the die).
GoodPath planGoodPath(const RobotModel& robot, const Workcell& cell, const CellCollision& polish,
                      const CellCollision& air, const std::vector<ToolPath>& paths_W,
                      const Eigen::VectorXd& home, const GoodPathOptions& options);

// The dense re-check of a trajectory: every 1 mm of TCP motion and every 0.01 rad of joint motion
// (options.dense_step_*) along each move between knots, the moves in the air (MoveKind::kLink)
// with `air`, the others with `polish`.
struct DenseCheck {
  long checked = 0, colliding = 0;
  std::vector<std::size_t> knots;  // the knots whose move in has a colliding configuration
};
DenseCheck denseCheck(const Trajectory& t, const CellCollision& polish, const CellCollision& air,
                      const GoodPathOptions& options);

// The good path's marks alone (its first step), for placement studies (planners/layout.h): each
// polish point of paths_W marked free (with its first free orientation: axis_W, tilt_rad, q),
// colliding or unreachable as planGoodPath marks it. `polish` null: reach only, nothing is
// marked colliding. Marking stops once more than max_not_free points are not free (-1: never):
// only the first `marked` records are then marked, the rest are left as they were made.
struct PolishMarks {
  std::vector<PointRecord> points;
  std::size_t marked = 0;
};
PolishMarks markPolishPoints(const RobotModel& robot, const Workcell& cell,
                             const CellCollision* polish, const std::vector<ToolPath>& paths_W,
                             const Eigen::VectorXd& home, const GoodPathOptions& options,
                             long max_not_free = -1);

// The surface grid (the paper's Fig. 11): each grid point (world frame, outward normal n) marked
// as a polish point would be, the tool along -n first, then tilted: free (with the orientation
// found), colliding at every orientation tried, or unreachable. Each point is solved by the full
// IK from the free configuration of the point before (the first from `home`). pass is -1, idx
// the point's index in the grid.
std::vector<PointRecord> markGrid(const RobotModel& robot, const Workcell& cell,
                                  const CellCollision& polish,
                                  const std::vector<SurfaceGridPoint>& grid_W,
                                  const Eigen::VectorXd& home, const GoodPathOptions& options);

// The time spent in moves that are not polishing.
double airTime(const Trajectory& t);

// marks.csv: face,pass,idx,x,y,z,mark,reason (a row per polish point, idx its global index).
std::string marksCsv(const std::vector<PointRecord>& points);
// marks.csv back (face, pass, global_point, p_W, mark, reason); throws InputError naming the file
// and line.
std::vector<PointRecord> readMarksCsv(const std::string& path);
// good_path.csv: t_s,kind,path,point,q1..qN,x,y,z,qw,qx,qy,qz (a row per knot; joints in
// radians, the TCP pose in the world frame).
std::string goodPathCsv(const Trajectory& t, int dof);

// The p-th percentile (0..100) of values (nearest rank); 0 when empty.
double percentile(std::vector<double> values, double p);

}  // namespace props
