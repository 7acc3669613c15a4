#pragma once
// The repair of moves that are not polishing: a joint-space query from one configuration to
// another, first as the straight joint move, then by OMPL (RRTConnect by default), the cell's
// hybrid collides(q) as the state validity checker and its continuous motion check
// (CellCollision::checkMotion, an absolute bound on how far any point of the arm moves) as the
// motion validator, simplified (reduce vertices, shortcut, B-spline smoothing) and re-checked
// segment by segment. A start or goal in collision, or no path within the time limit, is a
// reported failure, never a hang.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "twin/collision/cell_collision.h"
#include "twin/core/robot.h"
#include "twin/core/scenario.h"

namespace props {

struct RepairOptions {
  PlannerKind planner = PlannerKind::kRrtConnect;
  double time_limit_s = 1.0;  // per query
  std::uint32_t seed = 1;     // the same seed and queries: the same paths, bit for bit
  double range_rad = 0.3;     // the trees' longest step (RRTConnect, BiTRRT)
  // The motion check: no point of the arm moves more than this between two configurations
  // found clear by more than that (CellCollision::checkMotion).
  MotionOptions motion;
  bool simplify = true;
};

struct RepairResult {
  bool solved = false;
  bool direct = false;                // the straight joint move was free: OMPL not called
  bool planned = false;               // OMPL was asked (start and goal free, the straight move not)
  std::vector<Eigen::VectorXd> path;  // from the start to the goal, both included
  double plan_ms = 0.0;               // OMPL's planning and the simplification
  double length_before_rad = 0.0;     // joint-space length as planned
  double length_after_rad = 0.0;      // and simplified
  std::string failure;                // why not solved
};

class JointPlanner {
 public:
  // The robot and the collision model must outlive the planner.
  JointPlanner(const RobotModel& robot, const CellCollision& collision, RepairOptions options);
  ~JointPlanner();
  JointPlanner(const JointPlanner&) = delete;
  JointPlanner& operator=(const JointPlanner&) = delete;

  // The move from q_from to q_to. Query k (counted from 0) seeds OMPL's samplers with
  // (seed, k), so a run of queries repeats exactly.
  // direct_only: the straight move alone, OMPL not asked.
  RepairResult plan(const Eigen::VectorXd& q_from, const Eigen::VectorXd& q_to,
                    bool direct_only = false);

  const RepairOptions& options() const { return options_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RepairOptions options_;
};

// The joint-space length of a path (sum of the Euclidean lengths of its segments).
double jointPathLength(const std::vector<Eigen::VectorXd>& path);

}  // namespace props
