#pragma once
// The workloads of `props collide-bench`: the pierce-point method (at its calibrated eps_d), the
// hybrid and the exact check in one run, on random convex polytope pairs (random_pairs.h) and on
// the scenario's cell (cell_workload.h). Each workload is split: the first part calibrates eps_d
// (the largest margin a colliding pair needed, eq. 3-5; on the cell, calibratePierce), the rest
// is scored. Confusion matrices are against the exact check.

#include <string>

#include <nlohmann/json.hpp>

#include "twin/collision/cell_collision.h"

namespace props::bench {

struct CollideBenchOptions {
  std::string scenario = "scenarios/default.yaml";
  bool cell_only = false;
  std::string eps_per = "part";  // eps_d per pair of parts (bodies) or of their members
  // What eps_d must not miss: a colliding pair of parts (reported when any of its member pairs
  // is, eq. 2) or every colliding pair of members.
  std::string miss = "parts";
  CellCollisionOptions cell;  // the cell's geometry, the same for every method
};

// {"random_pairs": ..., "cell": ...} (no random_pairs with cell_only). Throws InputError for an
// eps_per or miss that is not one of the choices, or that do not go together.
nlohmann::json runCollideBench(const CollideBenchOptions& options);

}  // namespace props::bench
