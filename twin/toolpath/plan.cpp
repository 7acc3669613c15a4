#include "twin/toolpath/plan.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include "twin/core/error.h"
#include "twin/toolpath/assemble.h"
#include "twin/toolpath/contour.h"
#include "twin/toolpath/fill.h"
#include "twin/toolpath/ordering.h"
#include "twin/toolpath/patterns.h"
#include "twin/toolpath/raster.h"
#include "twin/toolpath/spiral.h"

namespace props {
namespace {

using namespace toolpath;

InputError evaluationFailed(const DieModel& die, int f, const SurfaceError& e) {
  return InputError(die.file + ": face " + std::to_string(f) +
                    ": surface evaluation failed: " + e.what());
}

// One face's passes: the pattern, the finishing ring of the rasters, the fill.
FacePlan planFace(const DieModel& die, const SurfacePatch& g, int f, const PatternSpec& pattern,
                  const ToolPathOptions& o) {
  FacePlan plan;
  plan.face = f;
  // The gap metrics across v (lines along u) and across u, shared by the rasters and the fill.
  const GapMetric metric_v = gapMetric(rasterFrame(g, true));
  const GapMetric metric_u = gapMetric(rasterFrame(g, false));
  try {
    plan.passes = pattern.passes({die, g, f, metric_v, metric_u, o});
  } catch (const SurfaceError& e) {
    throw evaluationFailed(die, f, e);
  }
  try {
    fillUncovered(g, metric_v, metric_u, o, plan.passes);
  } catch (const SurfaceError& e) {
    throw evaluationFailed(die, f, e);
  }
  plan.passes.erase(std::remove_if(plan.passes.begin(), plan.passes.end(),
                                   [](const Pass& p) { return p.empty(); }),
                    plan.passes.end());
  return plan;
}

}  // namespace

std::vector<int> plannedFaces(const DieModel& die, const ToolPathOptions& o) {
  if (!(o.step_over_m > 0) || !(o.spacing_m > 0) || !(o.tip_radius_m > 0) || !(o.chord_tol_m > 0) ||
      o.approach_height_m < 0 || !(o.feed_m_per_s > 0)) {
    throw InputError(
        "tool paths: step-over, spacing, tip radius, chord tolerance and feed must be positive "
        "and the approach height not negative");
  }
  std::vector<int> faces = o.faces;
  if (faces.empty()) {
    faces.resize(die.faces.size());
    std::iota(faces.begin(), faces.end(), 0);
  }
  for (int f : faces) {
    if (f < 0 || f >= static_cast<int>(die.faces.size())) {
      throw InputError(die.file + ": face " + std::to_string(f) + " is out of range (the die has " +
                       std::to_string(die.faces.size()) + " faces, 0 to " +
                       std::to_string(die.faces.size() - 1) + ")");
    }
  }
  return faces;
}

std::vector<ToolPath> planToolPaths(const DieModel& die,
                                    const std::vector<const SurfacePatch*>& faces,
                                    const ToolPathOptions& o) {
  const std::vector<int> planned = plannedFaces(die, o);
  const PatternSpec* pattern = patternNamed(o.pattern);
  if (!pattern) {
    throw InputError("tool paths: pattern '" + o.pattern + "': expected " +
                     patternNameList(" or "));
  }
  PROPS_DEMAND(faces.size() == die.faces.size());
  std::vector<FacePlan> plans;
  for (int f : planned) {
    const SurfacePatch* g = faces[static_cast<std::size_t>(f)];
    PROPS_DEMAND(g != nullptr);
    FacePlan plan = planFace(die, *g, f, *pattern, o);
    if (!plan.passes.empty()) plans.push_back(std::move(plan));
  }
  const Vec3 home(die.bounds.center().x(), die.bounds.center().y(),
                  die.bounds.max().z() + o.approach_height_m);
  if (o.order_faces) orderPlans(plans, home);
  const double safe_z = die.bounds.max().z() + o.approach_height_m;
  std::vector<ToolPath> paths;
  for (const FacePlan& plan : plans) {
    const ToolPathPoint* previous = paths.empty() ? nullptr : &paths.back().points.back();
    paths.push_back(
        assemble(*faces[static_cast<std::size_t>(plan.face)], plan, o, *pattern, previous, safe_z));
  }
  return paths;
}

void appendSurfaceGrid(const SurfacePatch& patch, int face, double spacing,
                       std::vector<SurfaceGridPoint>& grid) {
  // Even in both directions in the gap metric: neighbours at most `spacing` apart.
  const RasterFrame ru = rasterFrame(patch, true), rv = rasterFrame(patch, false);
  const GapMetric across_v = gapMetric(ru), across_u = gapMetric(rv);
  const int nv = std::max(1, static_cast<int>(std::ceil(across_v.total() / spacing)));
  const int nu = std::max(1, static_cast<int>(std::ceil(across_u.total() / spacing)));
  for (int j = 0; j < nv; ++j) {
    const double v = across_v.tAt((j + 0.5) * across_v.total() / nv);
    for (int i = 0; i < nu; ++i) {
      const double u = across_u.tAt((i + 0.5) * across_u.total() / nu);
      if (!patch.inside(u, v)) continue;
      SurfaceGridPoint q;
      q.face = face;
      q.u = u;
      q.v = v;
      patch.pointNormal(u, v, q.p, q.n);
      grid.push_back(q);
    }
  }
}

}  // namespace props
