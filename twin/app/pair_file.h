#pragma once
// The pair file of `props collide`: {"pairs":[{"a": PART, "b": PART}, ...]}, PART a list of
// convex polyhedra, each a list of planes [nx, ny, nz, d] (unit outward normal, inside where
// n.x <= d, metres).

#include <string>
#include <vector>

#include "twin/core/polyhedron.h"

namespace props {

struct PartPair {
  ConvexUnion a, b;
};

// At most 256 MiB, and kMaxPolyhedronPlanes planes a polyhedron. Throws InputError naming the
// file and the pair, part, polyhedron and plane.
std::vector<PartPair> readPairFile(const std::string& path);

}  // namespace props
