#pragma once
// Inside the tool-path planner: a face seen along a raster direction, and the gap metric that
// spaces iso-lines across it (shared by the rasters, the contour grid, the fill and the surface
// grid).

#include <algorithm>
#include <cstddef>
#include <vector>

#include "twin/core/surface_patch.h"

namespace props::toolpath {

// The face seen with a chosen raster direction: s runs along the raster lines, t across them.
struct RasterFrame {
  const SurfacePatch* face;
  bool along_u;  // lines of constant v (s = u)
  double s1, s2, t1, t2;
  Vec3 at(double s, double t) const { return along_u ? face->point(s, t) : face->point(t, s); }
  double u(double s, double t) const { return along_u ? s : t; }
  double v(double s, double t) const { return along_u ? t : s; }
  bool inside(double s, double t) const {
    return along_u ? face->inside(s, t) : face->inside(t, s);
  }
};

RasterFrame rasterFrame(const SurfacePatch& f, bool along_u);

// The cumulative gap metric across the face: D(t_j) = sum of the largest 3D distance between
// neighbouring iso-lines, over kAcrossSamples points of each line. Two lines whose metrics
// differ by g are nowhere farther apart than g (triangle inequality, point by point).
struct GapMetric {
  std::vector<double> t, d;
  double total() const { return d.back(); }
  double tAt(double metric) const {
    const auto it = std::lower_bound(d.begin(), d.end(), metric);
    if (it == d.begin()) return t.front();
    if (it == d.end()) return t.back();
    const std::size_t j = static_cast<std::size_t>(it - d.begin());
    const double w = (metric - d[j - 1]) / std::max(1e-300, d[j] - d[j - 1]);
    return t[j - 1] + w * (t[j] - t[j - 1]);
  }
};

GapMetric gapMetric(const RasterFrame& r);

// Length of the longest iso-line along s (the raster lines' extent).
double lineLength(const RasterFrame& r);

}  // namespace props::toolpath
