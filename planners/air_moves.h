#pragma once
// The good path's moves in the air, as the trajectory builder asks for them (AirMovePlanner): the
// straight joint move and the lifts kept straight where they are free, else planned by OMPL
// (JointPlanner); a query OMPL cannot solve is asked again by way of home. It keeps the
// statistics of what it did.

#include <map>
#include <optional>
#include <vector>

#include "planners/joint_planner.h"
#include "twin/collision/cell_collision.h"
#include "twin/core/trajectory.h"

namespace props {

struct AirMoveStats {
  long links = 0, direct_links = 0;  // moves asked for, and those kept straight
  long lift_links = 0;               // made as the short lift with a straight move above
  long via_home_links = 0;           // that OMPL found only by way of home
  long repairs = 0, repairs_solved = 0;
  std::vector<double> repair_ms;  // each OMPL query (planning and simplification)
  double length_before_rad = 0.0, length_after_rad = 0.0;  // over the solved repairs
};

class RepairedAirMoves final : public AirMovePlanner {
 public:
  // The planner, the collision model of the air (the tip against the die included), its data
  // and the arm's home must outlive this.
  RepairedAirMoves(JointPlanner& planner, const CellCollision& air, CellCollisionData& air_data,
                   const Eigen::VectorXd& home);

  Move plan(const Eigen::VectorXd& from, const Eigen::VectorXd& to, Attempt attempt) override;
  bool airFree(const Eigen::VectorXd& q) override;

  const AirMoveStats& stats() const { return stats_; }

 private:
  using JointPath = std::optional<std::vector<Eigen::VectorXd>>;
  // The way from q to home (once per configuration); nullopt when OMPL finds none.
  const JointPath& pathHome(const Eigen::VectorXd& q);
  // A query OMPL could not solve, asked again by way of home: both ends connect to it, or the
  // start is trapped, or the goal is cut off (either named).
  Move viaHome(const Eigen::VectorXd& from, const Eigen::VectorXd& to, std::string why);
  void count(const RepairResult& r, bool lengths);

  JointPlanner& planner_;
  const CellCollision& air_;
  CellCollisionData& air_data_;
  const Eigen::VectorXd& home_;
  std::map<std::vector<double>, JointPath> to_home_;
  AirMoveStats stats_;
};

}  // namespace props
