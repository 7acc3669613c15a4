#pragma once
// Inside the tool-path planner: the spiral pattern.

#include <vector>

#include "twin/toolpath/surface_point.h"
#include "twin/toolpath/tool_path_options.h"

namespace props::toolpath {

// One spiral through the contour levels that are a single closed ring each, then the rest as
// contour rings, then the deepest point if it is needed.
std::vector<Pass> spiralPasses(const SurfacePatch& f, const ToolPathOptions& o);

}  // namespace props::toolpath
