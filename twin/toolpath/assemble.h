#pragma once
// Inside the tool-path planner: a face's passes as one tool path, with the moves between them.

#include <vector>

#include "twin/core/tool_path.h"
#include "twin/toolpath/patterns.h"
#include "twin/toolpath/surface_point.h"
#include "twin/toolpath/tool_path_options.h"

namespace props::toolpath {

// A face's passes, in the order planned (reversed: to be run backwards).
struct FacePlan {
  int face = 0;
  std::vector<Pass> passes;
  bool reversed = false;
  const SurfacePoint& entry() const {
    return reversed ? passes.back().back() : passes.front().front();
  }
  const SurfacePoint& exit() const {
    return reversed ? passes.front().front() : passes.back().back();
  }
};

void reversePlan(FacePlan& plan);

// The path on one face: approach, passes joined along the surface where they can be (else
// retract and approach), retract; from `previous` (the end of the last face's path, if any) over
// the die at safe_z. Lead, tilt and the tilt limit set the tool axes.
ToolPath assemble(const SurfacePatch& f, const FacePlan& plan, const ToolPathOptions& o,
                  const PatternSpec& pattern, const ToolPathPoint* previous, double safe_z);

}  // namespace props::toolpath
