#pragma once
// Inside the tool-path planner: what the patterns leave uncovered, finished and filled.

#include <vector>

#include "twin/core/die.h"
#include "twin/toolpath/raster_frame.h"
#include "twin/toolpath/surface_point.h"
#include "twin/toolpath/tool_path_options.h"

namespace props::toolpath {

// Rasters clipped by an oblique trim leave its corners (and the tips of sliver faces) farther
// than the tip radius from any polish point. Where they leave more than 0.1 % of the face's area
// so, a finishing ring along the boundary is added: the level set of the boundary distance at
// half the tip radius (or half the step-over, if less).
void finishRasters(const DieModel& die, const SurfacePatch& f, int face, const ToolPathOptions& o,
                   std::vector<Pass>& passes);

// What no pass reaches: points of an even grid on the face (a quarter of the tip radius apart,
// in the gap metric of both directions, inside the trim by the exact classifier) farther than
// 0.9 tip radii from every polish point become polish points themselves, chained into passes
// where they lie within the spacing of each other. Slivers and the corners of oblique trims
// that no raster line or ring reaches are covered this way.
void fillUncovered(const SurfacePatch& f, const GapMetric& across_v, const GapMetric& across_u,
                   const ToolPathOptions& o, std::vector<Pass>& passes);

}  // namespace props::toolpath
