#include "twin/toolpath/contour.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "twin/toolpath/patterns.h"
#include "twin/toolpath/raster_frame.h"

namespace props::toolpath {

ContourLevels contourRings(const SurfacePatch& f, const ToolPathOptions& o, DistanceField& df) {
  // Half the step-over, and at least 60 nodes along the face's longer side.
  const double extent =
      std::max(lineLength(rasterFrame(f, true)), lineLength(rasterFrame(f, false)));
  df = distanceField(f, std::min(0.5 * o.step_over_m, extent / 60.0));
  ContourLevels c;
  if (!(df.max > 0.0)) return c;
  const int n = std::max(1, static_cast<int>(std::ceil(df.max / o.step_over_m)));
  c.gap = df.max / n;
  for (int k = 0; k < n; ++k) {
    std::vector<UvCurve> curves = levelCurves(df.d, df.nu, df.nv, (k + 0.5) * c.gap, f);
    for (UvCurve& curve : curves) {
      if (curve.closed && signedArea(curve) < 0) std::reverse(curve.uv.begin(), curve.uv.end());
    }
    if (!curves.empty()) c.rings.push_back(std::move(curves));
  }
  return c;
}

// A centre left farther than half the tip radius from the innermost ring (or a face too small
// for a ring) gets its deepest point as a pass of its own.
void addDeepestPoint(const SurfacePatch& f, const ToolPathOptions& o, const ContourLevels& c,
                     const DistanceField& df, std::vector<Pass>& passes) {
  if ((c.rings.empty() || 0.5 * c.gap > 0.5 * o.tip_radius_m) && df.max > 0.0 &&
      f.inside(df.deepest.u, df.deepest.v)) {
    passes.push_back({evaluate(f, df.deepest.u, df.deepest.v)});
  }
}

std::vector<Pass> contourPasses(const SurfacePatch& f, const ToolPathOptions& o) {
  DistanceField df;
  const ContourLevels levels_info = contourRings(f, o, df);
  std::vector<Pass> passes;
  for (const auto& level : levels_info.rings) {
    for (const UvCurve& c : level) {
      for (Pass& p : curvePasses(f, c, o.spacing_m, o.chord_tol_m)) passes.push_back(std::move(p));
    }
  }
  addDeepestPoint(f, o, levels_info, df, passes);
  return passes;
}

// Rings parallel to the face's boundary, outside in.
const PatternSpec& contourPattern() {
  static const PatternSpec spec = {
      "contour", [](const PatternFace& f) { return contourPasses(f.patch, f.options); }};
  return spec;
}

}  // namespace props::toolpath
