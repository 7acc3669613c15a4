#pragma once
// Inside the tool-path planner: points on a face and the thinning of sampled curves.

#include <cstddef>
#include <vector>

#include "twin/core/surface_patch.h"

namespace props::toolpath {

// A point on the face: parameters, position, outward normal.
struct SurfacePoint {
  double u = 0.0, v = 0.0;
  Vec3 p = Vec3::Zero();
  Vec3 n = Vec3::UnitZ();
};
using Pass = std::vector<SurfacePoint>;

// The face's point and outward normal at (u, v).
SurfacePoint evaluate(const SurfacePatch& f, double u, double v);

// Picks, from densely sampled points of a curve on the face, the points to keep: consecutive
// kept points at most `spacing` apart and every dropped point within `chord_tol` of the chord.
std::vector<std::size_t> thin(const std::vector<Vec3>& p, double spacing, double chord_tol);

}  // namespace props::toolpath
