#include "twin/toolpath/fill.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "twin/core/point_grid.h"
#include "twin/toolpath/distance_field.h"
#include "twin/toolpath/level_curves.h"

namespace props::toolpath {

// Rasters clipped by an oblique trim leave its corners (and the tips of sliver faces) farther
// than the tip radius from any polish point. Where they leave more than 0.1 % of the face's area
// so, a finishing ring along the boundary is added: the level set of the boundary distance at
// half the tip radius (or half the step-over, if less).
void finishRasters(const DieModel& die, const SurfacePatch& f, int face, const ToolPathOptions& o,
                   std::vector<Pass>& passes) {
  auto coverage = [&] {
    ToolPath probe;
    probe.face_index = face;
    for (const Pass& p : passes) {
      for (const SurfacePoint& s : p) {
        ToolPathPoint q;
        q.p_P = s.p;
        probe.points.push_back(q);
      }
    }
    return faceCoverage(die, {probe}, {face}, o.tip_radius_m)[0];
  };
  if (coverage() >= 0.999) return;
  const double extent =
      std::max(lineLength(rasterFrame(f, true)), lineLength(rasterFrame(f, false)));
  const DistanceField df = distanceField(f, std::min(0.25 * o.tip_radius_m, extent / 60.0));
  const double level = std::min(0.5 * o.tip_radius_m, std::min(0.5 * o.step_over_m, 0.5 * df.max));
  if (!(level > 0.0)) return;
  for (UvCurve& c : levelCurves(df.d, df.nu, df.nv, level, f)) {
    for (Pass& p : curvePasses(f, c, o.spacing_m, o.chord_tol_m)) passes.push_back(std::move(p));
  }
}

// What no pass reaches: points of an even grid on the face (a quarter of the tip radius apart,
// in the gap metric of both directions, inside the trim by the exact classifier) farther than
// 0.9 tip radii from every polish point become polish points themselves, chained into passes
// where they lie within the spacing of each other. Slivers and the corners of oblique trims
// that no raster line or ring reaches are covered this way.
void fillUncovered(const SurfacePatch& f, const GapMetric& across_v, const GapMetric& across_u,
                   const ToolPathOptions& o, std::vector<Pass>& passes) {
  std::vector<Vec3> polish;
  for (const Pass& p : passes) {
    for (const SurfacePoint& q : p) polish.push_back(q.p);
  }
  const double reach = 0.9 * o.tip_radius_m;
  const PointGrid covered(std::move(polish), reach);
  const double step = 0.25 * o.tip_radius_m;
  const int nv = std::clamp(static_cast<int>(std::ceil(across_v.total() / step)), 1, 2000);
  const int nu = std::clamp(static_cast<int>(std::ceil(across_u.total() / step)), 1, 2000);
  std::vector<SurfacePoint> missing;
  for (int j = 0; j < nv; ++j) {
    const double v = across_v.tAt((j + 0.5) * across_v.total() / nv);
    for (int i = 0; i < nu; ++i) {
      const double u = across_u.tAt((i + 0.5) * across_u.total() / nu);
      if (!f.insideFast(u, v)) continue;
      const Vec3 p = f.point(u, v);
      if (covered.anyWithin(p, reach)) continue;
      if (!f.inside(u, v)) continue;
      // Covered now by this one: skip its neighbours within the reach.
      bool near = false;
      for (const SurfacePoint& m : missing) near = near || (m.p - p).norm() < 0.5 * reach;
      if (!near) missing.push_back(evaluate(f, u, v));
    }
  }
  // Chains by nearest neighbour: a new pass where the next point is farther than the spacing.
  std::vector<bool> used(missing.size(), false);
  for (std::size_t start = 0; start < missing.size(); ++start) {
    if (used[start]) continue;
    Pass pass{missing[start]};
    used[start] = true;
    while (true) {
      std::size_t best = missing.size();
      double bd = o.spacing_m;
      for (std::size_t k = 0; k < missing.size(); ++k) {
        const double d = (missing[k].p - pass.back().p).norm();
        if (!used[k] && d <= bd) {
          bd = d;
          best = k;
        }
      }
      if (best == missing.size()) break;
      used[best] = true;
      pass.push_back(missing[best]);
    }
    passes.push_back(std::move(pass));
  }
}

}  // namespace props::toolpath
