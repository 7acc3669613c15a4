#pragma once
// eps_d for the pierce-point method on a cell (eq. 3-5), measured, not guessed: over a set of
// configurations, the margin each colliding pair needed before eq. 4-5 reported it, and eps_d
// a safety factor times the largest, per pair of parts (a robot body against a cell part, the
// die or another body) or per pair of their members.
//
// What must not be missed decides what a pair "needs". A pair of members needs the margin at
// which its own pierce points report it. A pair of parts, which collides when any pair of its
// members does (eq. 2), is reported as soon as any of its candidate member pairs is, colliding
// or not, so it needs the least margin over them: a union's deep members are caught at a small
// margin, where every grazing member pair would need a large one.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "twin/collision/cell_collision.h"

namespace props {

struct PierceCalibrationOptions {
  // Misses none of the colliding pairs of parts (true) or none of the colliding member pairs.
  bool miss_parts = true;
  // eps_d per pair of parts (true) or per pair of members (robot piece against part piece, the
  // die, or robot piece). Misses counted per pair of parts need eps_d per pair of parts.
  bool per_part_pair = true;
  double safety = 1.5;  // eps_d = safety x the largest margin needed
};

struct PierceCalibration {
  struct Entry {
    std::string pair;  // CellCollision::partPair, or describe() of a member pair
    double needed_m = 0.0;
    double eps_d_m = 0.0;
    long colliding = 0;  // colliding pairs seen (of parts or of members)
  };
  std::vector<Entry> entries;  // in key order
  double largest_needed_m = 0.0;
  // A pair never seen colliding gets the largest margin needed against the same kind of body
  // (robot, part, die; all of them when none of that kind collided).
  double unseen_eps_d_m[3] = {0.0, 0.0, 0.0};
  long configurations = 0;
  long colliding_pairs = 0;
};

// Calibrates on `configs` and sets the cell's margins (CellCollision::setPierceMargin). The
// truth is the exact check. Throws std::invalid_argument for misses per pair of parts with
// eps_d per pair of members.
PierceCalibration calibratePierce(CellCollision& cell, const std::vector<Eigen::VectorXd>& configs,
                                  const PierceCalibrationOptions& options = {});

}  // namespace props
