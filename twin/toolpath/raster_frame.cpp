#include "twin/toolpath/raster_frame.h"

namespace props::toolpath {

namespace {

constexpr int kAcrossSamples = 16;  // points per iso-line when measuring line gaps
constexpr int kMetricSteps = 200;   // steps of the cumulative gap metric across the face

}  // namespace

RasterFrame rasterFrame(const SurfacePatch& f, bool along_u) {
  if (along_u) return {&f, true, f.u1(), f.u2(), f.v1(), f.v2()};
  return {&f, false, f.v1(), f.v2(), f.u1(), f.u2()};
}

GapMetric gapMetric(const RasterFrame& r) {
  // Each sample line is walked along t (one B-spline span after another: the evaluator's cache
  // stays warm), the largest step over the lines kept for each t step.
  GapMetric m;
  std::vector<double> gap(kMetricSteps + 1, 0.0);
  for (int i = 0; i < kAcrossSamples; ++i) {
    const double s = r.s1 + (r.s2 - r.s1) * (i + 0.5) / kAcrossSamples;
    Vec3 prev = r.at(s, r.t1);
    for (int j = 1; j <= kMetricSteps; ++j) {
      const Vec3 p = r.at(s, r.t1 + (r.t2 - r.t1) * j / kMetricSteps);
      gap[static_cast<std::size_t>(j)] =
          std::max(gap[static_cast<std::size_t>(j)], (p - prev).norm());
      prev = p;
    }
  }
  for (int j = 0; j <= kMetricSteps; ++j) {
    m.t.push_back(r.t1 + (r.t2 - r.t1) * j / kMetricSteps);
    m.d.push_back((m.d.empty() ? 0.0 : m.d.back()) + gap[static_cast<std::size_t>(j)]);
  }
  return m;
}

// Length of the longest iso-line along s (the raster lines' extent).
double lineLength(const RasterFrame& r) {
  double longest = 0.0;
  for (int k = 0; k < 5; ++k) {
    const double t = r.t1 + (r.t2 - r.t1) * (k + 0.5) / 5;
    double length = 0.0;
    Vec3 prev = r.at(r.s1, t);
    for (int i = 1; i <= 64; ++i) {
      const Vec3 p = r.at(r.s1 + (r.s2 - r.s1) * i / 64, t);
      length += (p - prev).norm();
      prev = p;
    }
    longest = std::max(longest, length);
  }
  return longest;
}

}  // namespace props::toolpath
