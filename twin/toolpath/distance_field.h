#pragma once
// Inside the tool-path planner: the distance from a face's boundary over its parameter grid.

#include <vector>

#include "twin/core/surface_patch.h"

namespace props::toolpath {

// The distance of each grid node from the face's boundary (3D, to boundary points), negative
// outside the trim; and the grid's size.
struct DistanceField {
  int nu = 0, nv = 0;
  std::vector<double> d;
  double max = 0.0;
  UvPoint deepest;
};

// Grid nodes about `resolution` apart (8 to 400 along each side).
DistanceField distanceField(const SurfacePatch& f, double resolution);

}  // namespace props::toolpath
