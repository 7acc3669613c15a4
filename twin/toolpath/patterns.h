#pragma once
// The table of tool-path patterns (patterns.cpp): one line a pattern, its spec defined beside the
// code that makes its passes (raster.cpp: zigzag and oneway; contour.cpp; spiral.cpp). The
// scenario's process.pattern, props toolpath --pattern and the planner take the names from here.
// Adding a pattern is a file that defines its spec and a line in the table.

#include <string>
#include <vector>

#include "twin/core/die.h"
#include "twin/core/surface_patch.h"
#include "twin/toolpath/raster_frame.h"
#include "twin/toolpath/surface_point.h"
#include "twin/toolpath/tool_path_options.h"

namespace props {

// What a pattern makes its passes of: one face of the die, with the gap metrics the rasters and
// the fill share.
struct PatternFace {
  const DieModel& die;
  const SurfacePatch& patch;
  int face = -1;
  const toolpath::GapMetric& metric_v;  // across v (lines along u)
  const toolpath::GapMetric& metric_u;  // across u
  const ToolPathOptions& options;
};

struct PatternSpec {
  const char* name;  // process.pattern, --pattern, tool_path.pattern in the database
  // The face's passes, in the order they are polished (the fill comes after, for every pattern).
  std::vector<toolpath::Pass> (*passes)(const PatternFace& face);
  // Every pass entered from the air (oneway); otherwise consecutive passes are joined along the
  // surface where they can be.
  bool lift_between_passes = false;
};

const std::vector<const PatternSpec*>& pathPatterns();
// The pattern of that name; null for any other name.
const PatternSpec* patternNamed(const std::string& name);
// The names in the table's order, joined by ", " and the last by `last`.
std::string patternNameList(const char* last = ", ");

}  // namespace props
