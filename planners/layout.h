#pragma once
// Layout planning (the paper's section 2.1, found automatically): where the die should stand on
// its table (or the robot on the floor) so that every planned polish point can be worked.
//
// A placement is scored by the good path's own marks (markPolishPoints): the share of polish
// points that are reachable at a free orientation within the tilt limit and, where a collision
// model is used, collision-free. The tool axes follow the placement as the tool-path planner sets
// them (the cone leaned towards the robot, setToolAxes), so the points marked are the ones a run
// at that placement would plan. Ties are broken by a bonus of at most 0.01: the joint-limit
// margin, the dexterity (inverse condition number of the Jacobian) and the speed (feed time over
// the estimated cycle time) of the free points, a third each.
//
// The search: a grid over the placement (position every grid_m on the support, yaw every
// yaw_step_rad), each placement marked on an even subsample of the points by reach alone, in
// parallel, given up as soon as it cannot beat the best so far; then Nelder-Mead from the best
// grid placements on every point; then the best few and the given placement marked with the
// cell's collision model. The die stays on its table (its box within the table's top) and clear
// of the other parts; a robot base stays clear of the parts and the die.

#include <optional>
#include <string>
#include <vector>

#include "planners/good_path.h"
#include "twin/core/die.h"
#include "twin/core/enum_names.h"
#include "twin/core/robot.h"
#include "twin/core/scenario.h"
#include "twin/core/tool_path.h"

namespace props {

enum class LayoutVary { kDie, kRobot, kBoth };
template <>
const std::vector<std::pair<LayoutVary, const char*>>& enumNames<LayoutVary>();
const char* toString(LayoutVary vary);

struct LayoutOptions {
  LayoutVary vary = LayoutVary::kDie;
  double grid_m = 0.025;
  double yaw_step_rad = 15.0 * M_PI / 180.0;
  int threads = 0;          // 0: one per core
  int coarse_points = 240;  // points marked per grid placement (an even subsample; 0: all)
  int refine_starts = 3;    // grid placements refined by Nelder-Mead
  int refine_evaluations = 40;
  int final_candidates = 4;  // placements marked with the collision model at the end
  bool collision = true;     // false: reach only throughout
  // A face is worked at a placement when this share of its points is free.
  double face_ok_share = 0.995;
  // Per failing face: the grid placements tried for its nearest one, nearest first, and of those
  // it reaches, the ones checked with the collision model.
  // The grid placements tried are a few steps apart (nearest_spread_steps grid steps in
  // position, two yaw steps in yaw).
  int nearest_evaluations = 200;
  int nearest_collision_checks = 8;
  double nearest_spread_steps = 4.0;
  GoodPathOptions marking;  // the good path's options of the scenario (goodPathOptions)
  // The marking gives up sooner than the run's (marking): a pose inside the reach shell that no
  // start solves costs the run's solver 24 restarts of 30 Newton steps and 400 sweeps, at each
  // of 25 axes (a tenth of a second a point). Here: fewer restarts and steps, no deviation
  // sweeps (IkOptions::sweep_fallback), and the planned axis with one ring of tilted ones. A point
  // the run reaches only that way may be counted unreachable here; the applied scenario's run is
  // the proof.
  int ik_max_restarts = 0;  // the seed only
  int ik_max_newton_iterations = 15;
  int tilt_rings = 1;
  int azimuths = 6;
  // The grid's marking, a survey of thousands of placements, gives up sooner still: the planned
  // axis and the normal only, Newton from the two nearest branches.
  int grid_tilt_rings = 0;
  int grid_ik_branches = 2;
};

// Where the varied body stands: its position on its support (world x, y) and its heading (world
// yaw), with the cell's poses that follow (the other body where the scenario has it).
struct Placement {
  double x = 0.0, y = 0.0, yaw = 0.0;
  Iso3 X_WD = Iso3::Identity();
  Iso3 X_WB = Iso3::Identity();
};

struct FaceShare {
  int face = -1;
  long points = 0, free = 0, colliding = 0, unreachable = 0, joint_limits = 0;
  std::string why;  // the first point not free: the colliding pairs or the IK's reason
  double share() const {
    return points ? static_cast<double>(free) / static_cast<double>(points) : 0.0;
  }
  // A failing face: the nearest placement (of the grid, by position and yaw) where it is worked.
  std::optional<Placement> nearest;
};

struct PlacementScore {
  bool feasible = true;
  std::string infeasible;  // why not: off its table, into a part
  bool complete = true;    // every point marked (false: given up, it could not beat the best)
  bool collision = false;  // marked with the collision model
  long points = 0, marked = 0, free = 0, colliding = 0, unreachable = 0, joint_limits = 0;
  double reachable_fraction = 0.0;  // free / points
  double margin = 0.0;     // mean over free points of the least joint margin / half its range
  double dexterity = 0.0;  // mean of 1 / cond([J_v / L; J_w]) (L the reach) over ~200 free points
  double cycle_time_s = 0.0;  // estimate: polishing steps and the moves between paths
  double speed = 0.0;         // polish time at the feed / cycle_time_s
  double score = -1.0;        // reachable_fraction + 0.01 (margin + dexterity + speed) / 3
  double eval_ms = 0.0;
  double model_ms = 0.0;  // of eval_ms: building the collision model at the placement
  std::vector<FaceShare> faces;
};

// One placement evaluated by the grid search (for the reach map).
struct LayoutSample {
  Placement placement;
  PlacementScore score;
};

struct LayoutResult {
  LayoutVary vary = LayoutVary::kDie;
  Placement given_placement, best_placement;
  PlacementScore given, best;
  std::vector<LayoutSample> grid;
  long placements_evaluated = 0;  // every placement marked (grid, refinement, final, faces)
  double eval_ms_mean = 0.0;      // of the grid's placements
  double grid_s = 0.0;            // the grid's wall time (all threads)
  double search_s = 0.0;
  int threads = 1;
  std::string support;         // the die's table (vary die)
  Eigen::AlignedBox2d region;  // where the varied body may stand (x, y)
  bool works = false;          // the best placement works every planned face
  std::string verdict;         // what a person reads: works, or why not and the limiting face
};

// The world box of a box given in frame L, placed by X_WL (the box of its eight corners).
Eigen::AlignedBox3d placedBox(const Eigen::AlignedBox3d& b_L, const Iso3& X_WL);

// The scenario's cell with the varied body at (x, y, yaw) on its support: the die keeps its
// height, roll and pitch; the robot its height.
Placement placementAt(const Scenario& scenario, LayoutVary body, double x, double y, double yaw);
// The placement the scenario gives.
Placement givenPlacement(const Scenario& scenario, LayoutVary body);

// Scores one placement (every point, with the collision model when `collision`).
PlacementScore scorePlacement(const RobotModel& robot, const Scenario& scenario,
                              const DieModel& die, const std::vector<ToolPath>& paths_D,
                              const Eigen::VectorXd& home, const Placement& placement,
                              LayoutVary body, const LayoutOptions& options, bool collision);

// The search. paths_D: the planned tool paths in the die frame. Throws InputError when the die
// stands on no table (vary die) and for a grid of more than two million placements.
LayoutResult planLayout(const RobotModel& robot, const Scenario& scenario, const DieModel& die,
                        const std::vector<ToolPath>& paths_D, const Eigen::VectorXd& home,
                        const LayoutOptions& options);

}  // namespace props
