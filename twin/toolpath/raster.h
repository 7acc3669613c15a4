#pragma once
// Inside the tool-path planner: raster passes (zigzag, oneway), iso-lines clipped to the trim.

#include <vector>

#include "twin/toolpath/raster_frame.h"
#include "twin/toolpath/surface_point.h"
#include "twin/toolpath/tool_path_options.h"

namespace props::toolpath {

// Lines along the direction that needs fewer of them, evenly spaced in the gap metric (mu
// across v, mv across u); zigzag reverses every other line.
std::vector<Pass> rasterPasses(const SurfacePatch& f, const GapMetric& mu, const GapMetric& mv,
                               const ToolPathOptions& o, bool zigzag);

}  // namespace props::toolpath
