#include "twin/toolpath/raster.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "twin/toolpath/fill.h"
#include "twin/toolpath/patterns.h"

namespace props::toolpath {

namespace {

constexpr int kBisections = 30;  // trim boundary refinement along a line

// The parts of the iso-line at t that lie inside the trimmed face, as passes of points. The
// trim polygon gives the intervals; each end is then found exactly with the face's exact classifier
// (bisection in a small bracket) and moved 0.1 um into the face.
std::vector<Pass> clipLine(const RasterFrame& r, double t, double spacing, double chord_tol) {
  const SurfacePatch& trim = *r.face;  // its trim polygon's crossings and chord error
  std::vector<double> x = r.along_u ? trim.crossingsAtV(t) : trim.crossingsAtU(t);
  const double range = r.s2 - r.s1;
  auto exactEnd = [&](double s_poly, double inward) {
    // 0.1 um into the face, in the line's parameter, from the line's speed here.
    const double h = 1e-6 * range;
    const double speed = (r.at(s_poly + inward * h, t) - r.at(s_poly, t)).norm() / h;
    const double margin = std::min(1e-7 / std::max(speed, 1e-300), 1e-3 * range);
    // Past the polygon's own error, one exact check usually settles it.
    const double s_try = s_poly + inward * (2.0 * trim.chordError() + margin);
    if (r.inside(s_try, t)) return s_try;
    // Near a grazing crossing: bisect in a small bracket with the exact classifier.
    const double d = 1e-4 * range;
    double s_in = s_poly + inward * d, s_out = s_poly - inward * d;
    if (!r.inside(s_in, t)) return std::numeric_limits<double>::quiet_NaN();
    if (r.inside(s_out, t)) return s_out;
    for (int k = 0; k < kBisections; ++k) {
      const double m = 0.5 * (s_in + s_out);
      (r.inside(m, t) ? s_in : s_out) = m;
    }
    const double s_end = s_in + inward * margin;
    return r.inside(s_end, t) ? s_end : s_in;
  };
  // The intervals between crossings, each classified at its middle by the exact classifier, and
  // neighbours inside merged: a crossing the polygon counts twice (a seam, a gap between p-curves)
  // cannot turn the rest of the line inside out.
  std::vector<double> cuts{r.s1};
  for (double c : x) {
    if (c > cuts.back() && c < r.s2) cuts.push_back(c);
  }
  cuts.push_back(r.s2);
  std::vector<std::pair<double, double>> intervals;
  bool open = false;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const bool in =
        cuts[k + 1] - cuts[k] > 1e-12 * range && r.inside(0.5 * (cuts[k] + cuts[k + 1]), t);
    if (in && open) {
      intervals.back().second = cuts[k + 1];
    } else if (in) {
      intervals.push_back({cuts[k], cuts[k + 1]});
    }
    open = in;
  }
  std::vector<Pass> passes;
  for (const auto& [x0, x1] : intervals) {
    const double a = x0 == r.s1 && r.inside(x0, t) ? x0 : exactEnd(x0, +1.0);
    const double b = x1 == r.s2 && r.inside(x1, t) ? x1 : exactEnd(x1, -1.0);
    if (!(a < b)) continue;
    // Dense samples, thinned to the spacing and the chord tolerance.
    double length = 0.0;
    {
      Vec3 prev = r.at(a, t);
      for (int i = 1; i <= 16; ++i) {
        const Vec3 p = r.at(a + (b - a) * i / 16, t);
        length += (p - prev).norm();
        prev = p;
      }
    }
    const int n = std::clamp(static_cast<int>(std::ceil(3.0 * length / spacing)), 4, 200000);
    std::vector<double> params(static_cast<std::size_t>(n) + 1);
    std::vector<Vec3> p(params.size());
    for (int i = 0; i <= n; ++i) {
      params[static_cast<std::size_t>(i)] = i == n ? b : a + (b - a) * i / n;
      p[static_cast<std::size_t>(i)] = r.at(params[static_cast<std::size_t>(i)], t);
    }
    Pass pass;
    for (std::size_t i : thin(p, spacing, chord_tol)) {
      pass.push_back(evaluate(*r.face, r.u(params[i], t), r.v(params[i], t)));
    }
    passes.push_back(std::move(pass));
  }
  return passes;
}

}  // namespace

std::vector<Pass> rasterPasses(const SurfacePatch& f, const GapMetric& mu, const GapMetric& mv,
                               const ToolPathOptions& o, bool zigzag) {
  // Lines along the direction that needs fewer of them (the longer one).
  const RasterFrame ru = rasterFrame(f, true), rv = rasterFrame(f, false);
  const int nu = std::max(1, static_cast<int>(std::ceil(mu.total() / o.step_over_m)));
  const int nv = std::max(1, static_cast<int>(std::ceil(mv.total() / o.step_over_m)));
  const bool along_u = nu <= nv;
  const RasterFrame& r = along_u ? ru : rv;
  const GapMetric& m = along_u ? mu : mv;
  const int lines = along_u ? nu : nv;
  // Evenly spaced in the gap metric: at most the step-over apart, half of it from the ends.
  const double gap = m.total() / lines;
  std::vector<Pass> passes;
  for (int k = 0; k < lines; ++k) {
    const double t = m.tAt((k + 0.5) * gap);
    std::vector<Pass> segments = clipLine(r, t, o.spacing_m, o.chord_tol_m);
    if (zigzag && k % 2 == 1) {
      std::reverse(segments.begin(), segments.end());
      for (Pass& p : segments) std::reverse(p.begin(), p.end());
    }
    for (Pass& p : segments) {
      if (!p.empty()) passes.push_back(std::move(p));
    }
  }
  return passes;
}

// Rasters, finished with a ring along the boundary where they leave its corners uncovered:
// zigzag reverses every other line and joins them on the surface; oneway runs every line the same
// way and enters each from the air.
namespace {

std::vector<Pass> zigzagPasses(const PatternFace& f) {
  std::vector<Pass> passes = rasterPasses(f.patch, f.metric_v, f.metric_u, f.options, true);
  finishRasters(f.die, f.patch, f.face, f.options, passes);
  return passes;
}

std::vector<Pass> onewayPasses(const PatternFace& f) {
  std::vector<Pass> passes = rasterPasses(f.patch, f.metric_v, f.metric_u, f.options, false);
  finishRasters(f.die, f.patch, f.face, f.options, passes);
  return passes;
}

}  // namespace

const PatternSpec& zigzagPattern() {
  static const PatternSpec spec = {"zigzag", zigzagPasses, false};
  return spec;
}

const PatternSpec& onewayPattern() {
  static const PatternSpec spec = {"oneway", onewayPasses, true};
  return spec;
}

}  // namespace props::toolpath
