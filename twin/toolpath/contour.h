#pragma once
// Inside the tool-path planner: contour rings, level sets of the boundary distance.

#include <vector>

#include "twin/toolpath/distance_field.h"
#include "twin/toolpath/level_curves.h"
#include "twin/toolpath/tool_path_options.h"

namespace props::toolpath {

// Rings of the contour pattern, outermost first: level sets of the boundary distance, N of them
// evenly spaced by g = d_max / N <= step-over at (k + 1/2) g, so that no point of the face is
// farther than g / 2 from a ring (a strip narrower than the step-over gets one ring).
struct ContourLevels {
  std::vector<std::vector<UvCurve>> rings;
  double gap = 0.0;
};

// The rings, and in df the distance field they were taken from.
ContourLevels contourRings(const SurfacePatch& f, const ToolPathOptions& o, DistanceField& df);

// A centre left farther than half the tip radius from the innermost ring (or a face too small
// for a ring) gets its deepest point as a pass of its own.
void addDeepestPoint(const SurfacePatch& f, const ToolPathOptions& o, const ContourLevels& c,
                     const DistanceField& df, std::vector<Pass>& passes);

// The contour pattern: every ring, outermost first, then the deepest point if it is needed.
std::vector<Pass> contourPasses(const SurfacePatch& f, const ToolPathOptions& o);

}  // namespace props::toolpath
