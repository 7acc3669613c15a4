#pragma once
// The cell workload's member pairs in `props collide-bench`: the broad phase's candidate pairs
// of each scored configuration, posed and scored by each method against the exact check, per
// member pair and per pair of parts (eq. 2: parts collide when any of their member pairs does).

#include <map>
#include <string>
#include <vector>

#include "bench/collide_scoring.h"
#include "twin/collision/cell_collision.h"

namespace props::bench {

struct CellPairScores {
  MethodScore pierce, hybrid, exact;
  std::vector<double> error_m;
  Confusion pierce_by_kind[3];
  std::map<std::string, Confusion> pierce_by_class;
  Confusion pierce_parts;  // pairs of parts per configuration
  std::map<std::string, std::vector<double>> part_needed, part_free_dist;
  std::map<std::string, Confusion> pierce_parts_by_class;
  std::map<std::string, int> part_kind;  // the other body's kind (CellBody)
  long free_within_eps = 0;
  std::vector<double> free_dist, needed_scored;  // free pairs' distances; colliding pairs' margins
};

// Scores the candidate pairs of `configs`, a chunk of configurations at a time.
CellPairScores scoreCellPairs(const CellCollision& cell, CellCollisionData& data,
                              const std::vector<Eigen::VectorXd>& configs);

}  // namespace props::bench
