#include "twin/toolpath/spiral.h"

#include <algorithm>
#include <limits>
#include <utility>

#include "twin/toolpath/contour.h"
#include "twin/toolpath/patterns.h"

namespace props::toolpath {

namespace {

// Arc-length parameterized copy of a closed ring (3D lengths): point at fraction w of its length.
struct RingParam {
  std::vector<UvPoint> uv;
  std::vector<double> s;  // cumulative length, normalized to 1 at the closing point
  UvPoint at(double w) const {
    const auto it = std::lower_bound(s.begin(), s.end(), w);
    if (it == s.begin()) return uv.front();
    if (it == s.end()) return uv.back();
    const std::size_t j = static_cast<std::size_t>(it - s.begin());
    const double t = (w - s[j - 1]) / std::max(1e-300, s[j] - s[j - 1]);
    return {uv[j - 1].u + t * (uv[j].u - uv[j - 1].u), uv[j - 1].v + t * (uv[j].v - uv[j - 1].v)};
  }
};

RingParam ringParam(const SurfacePatch& f, const UvCurve& c, std::size_t start) {
  RingParam r;
  const std::size_t n = c.uv.size();
  for (std::size_t k = 0; k <= n; ++k) r.uv.push_back(c.uv[(start + k) % n]);
  r.s.push_back(0.0);
  for (std::size_t k = 1; k < r.uv.size(); ++k) {
    r.s.push_back(r.s.back() +
                  (f.point(r.uv[k].u, r.uv[k].v) - f.point(r.uv[k - 1].u, r.uv[k - 1].v)).norm());
  }
  for (double& x : r.s) x /= std::max(1e-300, r.s.back());
  return r;
}

}  // namespace

std::vector<Pass> spiralPasses(const SurfacePatch& f, const ToolPathOptions& o) {
  DistanceField df;
  const ContourLevels levels_info = contourRings(f, o, df);
  const auto& levels = levels_info.rings;
  // One spiral through the levels that are a single closed ring each; where a level splits (or
  // is open) the spiral ends and the rest is polished as contour rings.
  std::size_t nested = 0;
  while (nested < levels.size() && levels[nested].size() == 1 && levels[nested][0].closed &&
         levels[nested][0].uv.size() >= 3) {
    ++nested;
  }
  std::vector<Pass> passes;
  if (nested > 0) {
    UvCurve spiral;
    UvPoint start = levels[0][0].uv[0];
    for (std::size_t k = 0; k < nested; ++k) {
      const UvCurve& ring = levels[k][0];
      auto nearestIndex = [&](const UvCurve& c, const UvPoint& q) {
        std::size_t best = 0;
        double bd = std::numeric_limits<double>::max();
        const Vec3 pq = f.point(q.u, q.v);
        for (std::size_t i = 0; i < c.uv.size(); ++i) {
          const double d = (f.point(c.uv[i].u, c.uv[i].v) - pq).squaredNorm();
          if (d < bd) {
            bd = d;
            best = i;
          }
        }
        return best;
      };
      const RingParam a = ringParam(f, ring, nearestIndex(ring, start));
      const int samples = std::max(16, static_cast<int>(4 * a.uv.size()));
      if (k == 0 && nested > 1) {
        // The outermost ring whole first, so the boundary is covered all round.
        for (int i = 0; i < samples; ++i)
          spiral.uv.push_back(a.at(static_cast<double>(i) / samples));
      }
      if (k + 1 < nested) {
        const UvCurve& inner = levels[k + 1][0];
        const RingParam b = ringParam(f, inner, nearestIndex(inner, a.uv[0]));
        // One turn that moves from ring k to ring k+1 as it goes round.
        for (int i = 0; i < samples; ++i) {
          const double w = static_cast<double>(i) / samples;
          const UvPoint pa = a.at(w), pb = b.at(w);
          spiral.uv.push_back({(1 - w) * pa.u + w * pb.u, (1 - w) * pa.v + w * pb.v});
        }
        start = b.uv[0];
      } else {
        for (int i = 0; i <= samples; ++i)
          spiral.uv.push_back(a.at(static_cast<double>(i) / samples));
      }
    }
    for (Pass& p : curvePasses(f, spiral, o.spacing_m, o.chord_tol_m))
      passes.push_back(std::move(p));
  }
  for (std::size_t k = nested; k < levels.size(); ++k) {
    for (const UvCurve& c : levels[k]) {
      for (Pass& p : curvePasses(f, c, o.spacing_m, o.chord_tol_m)) passes.push_back(std::move(p));
    }
  }
  addDeepestPoint(f, o, levels_info, df, passes);
  return passes;
}

// One spiral from the boundary inwards.
const PatternSpec& spiralPattern() {
  static const PatternSpec spec = {
      "spiral", [](const PatternFace& f) { return spiralPasses(f.patch, f.options); }};
  return spec;
}

}  // namespace props::toolpath
