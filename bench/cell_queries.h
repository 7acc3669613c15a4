#pragma once
// The cell workload's whole queries in `props collide-bench`: collides(q) per method over the
// scored configurations, best of three, against the exact method's answers.

#include <vector>

#include "bench/collide_scoring.h"
#include "twin/collision/cell_collision.h"

namespace props::bench {

struct CellQueries {
  json report;         // per method, and "inside_die" (the exact method's point-in-solid finds)
  long colliding = 0;  // configurations the exact method calls colliding
};

// Leaves the cell set to the last method timed (pierce).
CellQueries scoreQueries(CellCollision& cell, CellCollisionData& data,
                         const std::vector<Eigen::VectorXd>& configs);

}  // namespace props::bench
