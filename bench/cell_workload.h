#pragma once
// The cell workload of `props collide-bench`: the scenario's robot links and tool against its die
// and cell parts and each other, at random configurations within the joint limits (the broad
// phase's candidate pairs), the cell's geometry (pieces split to an aspect, the die's shell of
// prisms) the same for every method. 40,000 configurations calibrate eps_d (calibratePierce),
// 20,000 more are scored: confusion matrices against the exact check per member pair, per pair
// of parts and per configuration.

#include <string>

#include "bench/collide_scoring.h"
#include "twin/collision/cell_collision.h"

namespace props::bench {

// The report's "cell" object. eps_d per pair of parts (else of members); eps_d misses no
// colliding pair of parts (else of members).
json cellWorkload(const std::string& scenario_file, const CellCollisionOptions& options,
                  bool eps_per_part, bool miss_parts);

}  // namespace props::bench
