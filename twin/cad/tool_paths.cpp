// Polishing tool paths on the die's exact faces: rasters (zigzag, oneway), contours and spirals,
// clipped to the trim, with approach, retract and link moves, ordered to shorten air moves.

#include <Standard_Failure.hxx>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "twin/cad/cad_shape.h"
#include "twin/cad/die_model.h"
#include "twin/cad/face_geometry.h"
#include "twin/core/error.h"
#include "twin/core/point_grid.h"

namespace props {
namespace {

// A point on the face: parameters, position, outward normal.
struct SurfacePoint {
  double u = 0.0, v = 0.0;
  Vec3 p = Vec3::Zero();
  Vec3 n = Vec3::UnitZ();
};
using Pass = std::vector<SurfacePoint>;

constexpr int kAcrossSamples = 16;  // points per iso-line when measuring line gaps
constexpr int kMetricSteps = 200;   // steps of the cumulative gap metric across the face
constexpr int kBisections = 30;     // trim boundary refinement along a line

// --- Rasters -----------------------------------------------------------------------------------

// The face seen with a chosen raster direction: s runs along the raster lines, t across them.
struct RasterFrame {
  const FaceGeometry* face;
  bool along_u;  // lines of constant v (s = u)
  double s1, s2, t1, t2;
  Vec3 at(double s, double t) const { return along_u ? face->point(s, t) : face->point(t, s); }
  double u(double s, double t) const { return along_u ? s : t; }
  double v(double s, double t) const { return along_u ? t : s; }
  bool inside(double s, double t) const {
    return along_u ? face->inside(s, t) : face->inside(t, s);
  }
};

RasterFrame rasterFrame(const FaceGeometry& f, bool along_u) {
  if (along_u) return {&f, true, f.u1(), f.u2(), f.v1(), f.v2()};
  return {&f, false, f.v1(), f.v2(), f.u1(), f.u2()};
}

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

SurfacePoint evaluate(const FaceGeometry& f, double u, double v) {
  SurfacePoint sp;
  sp.u = u;
  sp.v = v;
  f.pointNormal(u, v, sp.p, sp.n);
  return sp;
}

// Picks, from densely sampled points of a curve on the face, the points to keep: consecutive
// kept points at most `spacing` apart and every dropped point within `chord_tol` of the chord.
std::vector<std::size_t> thin(const std::vector<Vec3>& p, double spacing, double chord_tol) {
  std::vector<std::size_t> keep;
  if (p.empty()) return keep;
  keep.push_back(0);
  std::size_t a = 0;
  while (a + 1 < p.size()) {
    std::size_t b = a + 1;
    while (b + 1 < p.size()) {
      const std::size_t c = b + 1;
      if ((p[c] - p[a]).norm() > spacing) break;
      const Vec3 d = p[c] - p[a];
      const double len2 = d.squaredNorm();
      bool straight = true;
      for (std::size_t k = a + 1; k < c && straight; ++k) {
        const Vec3 e = p[k] - p[a];
        const double w = len2 > 0 ? std::clamp(e.dot(d) / len2, 0.0, 1.0) : 0.0;
        straight = (e - w * d).norm() <= chord_tol;
      }
      if (!straight) break;
      b = c;
    }
    keep.push_back(b);
    a = b;
  }
  return keep;
}

// The parts of the iso-line at t that lie inside the trimmed face, as passes of points. The
// trim polygon gives the intervals; each end is then found exactly with OpenCASCADE's classifier
// (bisection in a small bracket) and moved 0.1 um into the face.
std::vector<Pass> clipLine(const RasterFrame& r, double t, double spacing, double chord_tol) {
  const TrimPolygon& trim = r.face->trim();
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

std::vector<Pass> rasterPasses(const FaceGeometry& f, const GapMetric& mu, const GapMetric& mv,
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

// --- Contours and spirals ----------------------------------------------------------------------

// A closed or open curve in the parameter plane.
struct UvCurve {
  std::vector<UvPoint> uv;
  bool closed = false;
};

// Level sets of a scalar field sampled on a regular (nu+1) x (nv+1) grid over the face's
// parameter rectangle, by marching squares; crossings are shared by neighbouring cells, so the
// segments chain into curves exactly.
std::vector<UvCurve> levelCurves(const std::vector<double>& field, int nu, int nv, double level,
                                 const FaceGeometry& f) {
  auto value = [&](int i, int j) { return field[static_cast<std::size_t>(j * (nu + 1) + i)]; };
  auto uvOf = [&](int i, int j) {
    return UvPoint{f.u1() + (f.u2() - f.u1()) * i / nu, f.v1() + (f.v2() - f.v1()) * j / nv};
  };
  // Edge ids: 2 * node for the edge to the right (i+1), 2 * node + 1 for the edge up (j+1).
  auto edgeId = [&](int i, int j, bool up) { return 2L * (j * (nu + 1) + i) + (up ? 1 : 0); };
  auto crossing = [&](long id) {
    const long node = id / 2;
    const int i = static_cast<int>(node % (nu + 1)), j = static_cast<int>(node / (nu + 1));
    const int i2 = (id % 2) ? i : i + 1, j2 = (id % 2) ? j + 1 : j;
    const double a = value(i, j) - level, b = value(i2, j2) - level;
    const double w = a / (a - b);
    const UvPoint p = uvOf(i, j), q = uvOf(i2, j2);
    return UvPoint{p.u + w * (q.u - p.u), p.v + w * (q.v - p.v)};
  };
  std::map<long, std::vector<long>> links;  // crossing -> the crossings it joins
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const bool b0 = value(i, j) > level, b1 = value(i + 1, j) > level;
      const bool b2 = value(i + 1, j + 1) > level, b3 = value(i, j + 1) > level;
      const long e0 = edgeId(i, j, false), e1 = edgeId(i + 1, j, true);
      const long e2 = edgeId(i, j + 1, false), e3 = edgeId(i, j, true);
      std::vector<long> cut;
      if (b0 != b1) cut.push_back(e0);
      if (b1 != b2) cut.push_back(e1);
      if (b2 != b3) cut.push_back(e2);
      if (b3 != b0) cut.push_back(e3);
      if (cut.size() == 2) {
        links[cut[0]].push_back(cut[1]);
        links[cut[1]].push_back(cut[0]);
      } else if (cut.size() == 4) {
        // A saddle: the centre's value decides which corners join.
        const double centre =
            0.25 * (value(i, j) + value(i + 1, j) + value(i + 1, j + 1) + value(i, j + 1));
        const bool join02 = (centre > level) == b0;
        const long pairs[2][2] = {{e0, join02 ? e1 : e3}, {e2, join02 ? e3 : e1}};
        for (const auto& pr : pairs) {
          links[pr[0]].push_back(pr[1]);
          links[pr[1]].push_back(pr[0]);
        }
      }
    }
  }
  std::vector<UvCurve> curves;
  std::map<long, bool> used;
  auto walk = [&](long start) {
    UvCurve c;
    std::vector<long> ids{start};
    used[start] = true;
    long current = start;
    while (true) {
      long next = -1;
      for (long n : links[current]) {
        if (!used[n]) {
          next = n;
          break;
        }
      }
      if (next < 0) break;
      used[next] = true;
      ids.push_back(next);
      current = next;
    }
    const auto& first = links[start];
    c.closed = ids.size() > 2 && std::find(first.begin(), first.end(), ids.back()) != first.end();
    for (long id : ids) c.uv.push_back(crossing(id));
    return c;
  };
  // Open curves first (from their ends), then the closed loops.
  for (const auto& [id, to] : links) {
    if (to.size() == 1 && !used[id]) curves.push_back(walk(id));
  }
  for (const auto& [id, to] : links) {
    if (!used[id]) curves.push_back(walk(id));
  }
  return curves;
}

// Resamples a parameter-plane curve by its 3D length, at most `spacing` apart, keeping only the
// points inside the trim (a curve that leaves it splits).
std::vector<Pass> curvePasses(const FaceGeometry& f, const UvCurve& c, double spacing,
                              double chord_tol) {
  std::vector<UvPoint> uv = c.uv;
  if (c.closed && !uv.empty()) uv.push_back(uv.front());
  // Dense points: each polyline segment split so its 3D length is under spacing / 4.
  std::vector<UvPoint> dense;
  std::vector<Vec3> p;
  for (std::size_t k = 0; k + 1 < uv.size(); ++k) {
    const Vec3 a = f.point(uv[k].u, uv[k].v), b = f.point(uv[k + 1].u, uv[k + 1].v);
    const int n = std::max(1, static_cast<int>(std::ceil(4.0 * (b - a).norm() / spacing)));
    for (int i = 0; i < n; ++i) {
      const double w = static_cast<double>(i) / n;
      dense.push_back(
          {uv[k].u + w * (uv[k + 1].u - uv[k].u), uv[k].v + w * (uv[k + 1].v - uv[k].v)});
    }
  }
  if (!uv.empty()) dense.push_back(uv.back());
  std::vector<Pass> passes;
  std::vector<UvPoint> run;
  auto flush = [&] {
    if (run.size() >= 2) {
      std::vector<Vec3> q;
      for (const UvPoint& x : run) q.push_back(f.point(x.u, x.v));
      Pass pass;
      for (std::size_t k : thin(q, spacing, chord_tol))
        pass.push_back(evaluate(f, run[k].u, run[k].v));
      passes.push_back(std::move(pass));
    }
    run.clear();
  };
  for (const UvPoint& x : dense) {
    if (f.insideFast(x.u, x.v)) {
      run.push_back(x);
    } else {
      flush();
    }
  }
  flush();
  return passes;
}

// The distance of each grid node from the face's boundary (3D, to boundary points), negative
// outside the trim; and the grid's size.
struct DistanceField {
  int nu = 0, nv = 0;
  std::vector<double> d;
  double max = 0.0;
  UvPoint deepest;
};

DistanceField distanceField(const FaceGeometry& f, double resolution) {
  DistanceField df;
  const RasterFrame ru = rasterFrame(f, true), rv = rasterFrame(f, false);
  df.nu = std::clamp(static_cast<int>(std::ceil(lineLength(ru) / resolution)), 8, 400);
  df.nv = std::clamp(static_cast<int>(std::ceil(lineLength(rv) / resolution)), 8, 400);
  std::vector<Vec3> edge_points = f.boundaryPoints(resolution);
  Eigen::AlignedBox3d box;
  for (const Vec3& p : edge_points) box.extend(p);
  const double reach = 2.0 * box.diagonal().norm() + 1.0;  // farther than any point of the face
  const PointGrid boundary(std::move(edge_points),
                           std::max(4 * resolution, box.diagonal().norm() / 10));
  df.d.resize(static_cast<std::size_t>((df.nu + 1) * (df.nv + 1)));
  for (int j = 0; j <= df.nv; ++j) {
    for (int i = 0; i <= df.nu; ++i) {
      const double u = f.u1() + (f.u2() - f.u1()) * i / df.nu;
      const double v = f.v1() + (f.v2() - f.v1()) * j / df.nv;
      double dist = 0.0;
      boundary.nearest(f.point(u, v), reach, &dist);
      const bool in = f.insideFast(u, v);
      df.d[static_cast<std::size_t>(j * (df.nu + 1) + i)] = in ? dist : -dist;
      if (in && dist > df.max) {
        df.max = dist;
        df.deepest = {u, v};
      }
    }
  }
  return df;
}

double signedArea(const UvCurve& c) {
  double a = 0.0;
  for (std::size_t k = 0; k < c.uv.size(); ++k) {
    const UvPoint& p = c.uv[k];
    const UvPoint& q = c.uv[(k + 1) % c.uv.size()];
    a += p.u * q.v - q.u * p.v;
  }
  return 0.5 * a;
}

// Rings of the contour pattern, outermost first: level sets of the boundary distance, N of them
// evenly spaced by g = d_max / N <= step-over at (k + 1/2) g, so that no point of the face is
// farther than g / 2 from a ring (a strip narrower than the step-over gets one ring).
struct ContourLevels {
  std::vector<std::vector<UvCurve>> rings;
  double gap = 0.0;
};

ContourLevels contourRings(const FaceGeometry& f, const ToolPathOptions& o, DistanceField& df) {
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
void addDeepestPoint(const FaceGeometry& f, const ToolPathOptions& o, const ContourLevels& c,
                     const DistanceField& df, std::vector<Pass>& passes) {
  if ((c.rings.empty() || 0.5 * c.gap > 0.5 * o.tip_radius_m) && df.max > 0.0 &&
      f.inside(df.deepest.u, df.deepest.v)) {
    passes.push_back({evaluate(f, df.deepest.u, df.deepest.v)});
  }
}

std::vector<Pass> contourPasses(const FaceGeometry& f, const ToolPathOptions& o) {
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

RingParam ringParam(const FaceGeometry& f, const UvCurve& c, std::size_t start) {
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

std::vector<Pass> spiralPasses(const FaceGeometry& f, const ToolPathOptions& o) {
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

// Rasters clipped by an oblique trim leave its corners (and the tips of sliver faces) farther
// than the tip radius from any polish point. Where they leave more than 0.1 % of the face's area
// so, a finishing ring along the boundary is added: the level set of the boundary distance at
// half the tip radius (or half the step-over, if less).
void finishRasters(const DieModel& die, const FaceGeometry& f, int face, const ToolPathOptions& o,
                   std::vector<Pass>& passes) {
  auto coverage = [&] {
    ToolPath probe;
    probe.face_index = face;
    for (const Pass& p : passes) {
      for (const SurfacePoint& s : p) {
        ToolPathPoint q;
        q.p_W = s.p;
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
void fillUncovered(const FaceGeometry& f, const GapMetric& across_v, const GapMetric& across_u,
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

// --- Assembly: moves between passes, tool axes, the sequence of faces --------------------------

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

void reversePlan(FacePlan& plan) {
  std::reverse(plan.passes.begin(), plan.passes.end());
  for (Pass& p : plan.passes) std::reverse(p.begin(), p.end());
}

// The tool axis at a polish point: -n, turned by the lead angle toward the direction of travel
// and by the tilt angle about it.
Vec3 toolAxis(const Vec3& n, const Vec3& travel, double lead, double tilt) {
  Vec3 axis = -n;
  if (lead == 0.0 && tilt == 0.0) return axis;
  Vec3 t = travel - travel.dot(n) * n;
  if (t.norm() < 1e-12) return axis;
  t.normalize();
  const Vec3 side = n.cross(t);
  axis = Eigen::AngleAxisd(tilt, t) * (Eigen::AngleAxisd(lead, side) * axis);
  return axis.normalized();
}

// The axis turned towards `down` (in the plane of the two) where it leans farther than max_tilt.
Vec3 limitTilt(const Vec3& axis, const Vec3& down, double max_tilt) {
  const double tilt = std::acos(std::clamp(axis.dot(down), -1.0, 1.0));
  if (tilt <= max_tilt) return axis;
  Vec3 side = axis - axis.dot(down) * down;
  if (side.norm() < 1e-12) side = down.unitOrthogonal();  // opposite: any plane
  return (std::cos(max_tilt) * down + std::sin(max_tilt) * side.normalized()).normalized();
}

ToolPathPoint pathPoint(const Vec3& p, const SurfacePoint& at, const Vec3& axis, MoveKind kind,
                        int pass, double feed) {
  ToolPathPoint q;
  q.p_W = p;
  q.n_W = at.n;
  q.axis_W = axis;
  q.kind = kind;
  q.pass = pass;
  q.feed_m_per_s = feed;
  return q;
}

// Can the tool go from the end of one pass to the start of the next along the surface? When the
// straight parameter-plane segment between them stays inside the face and is short.
bool surfaceLink(const FaceGeometry& f, const SurfacePoint& a, const SurfacePoint& b,
                 double max_length, double spacing, std::vector<SurfacePoint>& link) {
  if ((b.p - a.p).norm() > max_length) return false;
  // Points at most `spacing` apart: as many as the straight distance needs, doubled while the
  // surface bends the link longer.
  for (int n = std::max(2, static_cast<int>(std::ceil((b.p - a.p).norm() / spacing)) + 1);
       n <= 4096; n *= 2) {
    link.clear();
    double length = 0.0, longest = 0.0;
    Vec3 prev = a.p;
    for (int i = 1; i <= n; ++i) {
      const double w = static_cast<double>(i) / n;
      const double u = a.u + w * (b.u - a.u), v = a.v + w * (b.v - a.v);
      const Vec3 p = i == n ? b.p : f.point(u, v);
      if (i < n) {
        if (!f.insideFast(u, v)) return false;
        link.push_back(evaluate(f, u, v));
      }
      length += (p - prev).norm();
      longest = std::max(longest, (p - prev).norm());
      prev = p;
    }
    if (length > max_length) return false;
    if (longest <= spacing) return true;
  }
  return false;
}

ToolPath assemble(const FaceGeometry& f, const FacePlan& plan, const ToolPathOptions& o,
                  PathPattern pattern, const ToolPathPoint* previous, double safe_z) {
  ToolPath path;
  path.face_index = plan.face;
  path.pattern = toString(pattern);
  const double h = o.approach_height_m, feed = o.feed_m_per_s;
  const SurfacePoint& first = plan.passes.front().front();
  if (previous) {
    // From the previous face: over the die at the safe height.
    const Vec3 up = Vec3(previous->p_W.x(), previous->p_W.y(), std::max(safe_z, previous->p_W.z()));
    const Vec3 above = first.p + h * first.n;
    const Vec3 down = Vec3(above.x(), above.y(), std::max(safe_z, above.z()));
    path.points.push_back(pathPoint(up, first, previous->axis_W, MoveKind::kLink, 0, feed));
    path.points.push_back(pathPoint(down, first, -first.n, MoveKind::kLink, 0, feed));
  }
  const bool lift_always = pattern == PathPattern::kOneway;
  std::vector<SurfacePoint> link;
  for (std::size_t k = 0; k < plan.passes.size(); ++k) {
    const Pass& pass = plan.passes[k];
    const int pass_no = static_cast<int>(k);
    const bool joined = k > 0 && !lift_always &&
                        surfaceLink(f, plan.passes[k - 1].back(), pass.front(),
                                    2.0 * o.step_over_m + o.spacing_m, o.spacing_m, link);
    if (joined) {
      for (const SurfacePoint& s : link) {
        path.points.push_back(pathPoint(s.p, s, -s.n, MoveKind::kPolish, pass_no, feed));
      }
    } else {
      if (k > 0) {
        const SurfacePoint& end = plan.passes[k - 1].back();
        path.points.push_back(
            pathPoint(end.p + h * end.n, end, -end.n, MoveKind::kRetract, pass_no - 1, feed));
      }
      path.points.push_back(pathPoint(pass.front().p + h * pass.front().n, pass.front(),
                                      -pass.front().n, MoveKind::kApproach, pass_no, feed));
    }
    for (const SurfacePoint& s : pass) {
      path.points.push_back(pathPoint(s.p, s, -s.n, MoveKind::kPolish, pass_no, feed));
    }
  }
  const SurfacePoint& last = plan.passes.back().back();
  path.points.push_back(pathPoint(last.p + h * last.n, last, -last.n, MoveKind::kRetract,
                                  static_cast<int>(plan.passes.size()) - 1, feed));
  // Lead and tilt from the direction of travel along each run in contact; the moves onto and off
  // the surface keep the axis the tool has in contact.
  auto& pts = path.points;
  if (o.lead_rad != 0.0 || o.tilt_rad != 0.0) {
    auto polish = [&](std::size_t i) { return pts[i].kind == MoveKind::kPolish; };
    std::vector<Vec3> axes(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!polish(i)) continue;
      const std::size_t a = i > 0 && polish(i - 1) ? i - 1 : i;
      const std::size_t b = i + 1 < pts.size() && polish(i + 1) ? i + 1 : i;
      axes[i] = toolAxis(pts[i].n_W, pts[b].p_W - pts[a].p_W, o.lead_rad, o.tilt_rad);
    }
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (polish(i)) pts[i].axis_W = axes[i];
    }
  }
  if (o.max_tilt_rad > 0.0) {
    const Vec3 down = o.tilt_axis.normalized();
    for (ToolPathPoint& p : pts) p.axis_W = limitTilt(p.axis_W, down, o.max_tilt_rad);
  }
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (pts[i].kind == MoveKind::kApproach && i + 1 < pts.size()) pts[i].axis_W = pts[i + 1].axis_W;
    if (pts[i].kind == MoveKind::kRetract && i > 0) pts[i].axis_W = pts[i - 1].axis_W;
  }
  return path;
}

// Orders the faces (and chooses each one's direction) to shorten the air moves between them:
// nearest neighbour from the face nearest `home`, then 2-opt moves (a reversed run of faces is
// also run backwards, so only its two ends change cost) until none helps.
void orderPlans(std::vector<FacePlan>& plans, const Vec3& home) {
  if (plans.size() < 2) return;
  std::vector<FacePlan> order;
  std::vector<bool> used(plans.size(), false);
  Vec3 at = home;
  for (std::size_t step = 0; step < plans.size(); ++step) {
    double best = std::numeric_limits<double>::max();
    std::size_t bi = 0;
    bool brev = false;
    for (std::size_t i = 0; i < plans.size(); ++i) {
      if (used[i]) continue;
      const double d0 = (plans[i].passes.front().front().p - at).norm();
      const double d1 = (plans[i].passes.back().back().p - at).norm();
      if (d0 < best) {
        best = d0;
        bi = i;
        brev = false;
      }
      if (d1 < best) {
        best = d1;
        bi = i;
        brev = true;
      }
    }
    used[bi] = true;
    order.push_back(plans[bi]);
    order.back().reversed = brev;
    at = order.back().exit().p;
  }
  auto d = [](const Vec3& a, const Vec3& b) { return (a - b).norm(); };
  bool improved = true;
  for (int sweep = 0; improved && sweep < 100; ++sweep) {
    improved = false;
    for (std::size_t a = 0; a < order.size(); ++a) {
      for (std::size_t b = a; b < order.size(); ++b) {
        const Vec3 before = a == 0 ? home : order[a - 1].exit().p;
        const bool has_after = b + 1 < order.size();
        const double old_cost = d(before, order[a].entry().p) +
                                (has_after ? d(order[b].exit().p, order[b + 1].entry().p) : 0.0);
        const double new_cost = d(before, order[b].exit().p) +
                                (has_after ? d(order[a].entry().p, order[b + 1].entry().p) : 0.0);
        if (new_cost < old_cost - 1e-12) {
          std::reverse(order.begin() + static_cast<long>(a),
                       order.begin() + static_cast<long>(b) + 1);
          for (std::size_t k = a; k <= b; ++k) order[k].reversed = !order[k].reversed;
          improved = true;
        }
      }
    }
  }
  for (FacePlan& p : order) {
    if (p.reversed) reversePlan(p);
    p.reversed = false;
  }
  plans = std::move(order);
}

}  // namespace

std::vector<SurfaceGridPoint> surfaceGrid(const DieModel& die, double spacing,
                                          const std::vector<int>& faces) {
  if (!die.shape) throw InputError(die.file + ": a surface grid needs an IGES or STEP die");
  if (!(spacing > 0)) throw InputError("surface grid: the spacing must be positive");
  std::vector<SurfaceGridPoint> grid;
  for (int f : faces) {
    if (f < 0 || f >= static_cast<int>(die.faces.size())) {
      throw InputError(die.file + ": face " + std::to_string(f) + " is out of range");
    }
    const FaceGeometry g(die.shape->faces[static_cast<std::size_t>(f)]);
    // Even in both directions in the gap metric: neighbours at most `spacing` apart.
    const RasterFrame ru = rasterFrame(g, true), rv = rasterFrame(g, false);
    const GapMetric across_v = gapMetric(ru), across_u = gapMetric(rv);
    const int nv = std::max(1, static_cast<int>(std::ceil(across_v.total() / spacing)));
    const int nu = std::max(1, static_cast<int>(std::ceil(across_u.total() / spacing)));
    for (int j = 0; j < nv; ++j) {
      const double v = across_v.tAt((j + 0.5) * across_v.total() / nv);
      for (int i = 0; i < nu; ++i) {
        const double u = across_u.tAt((i + 0.5) * across_u.total() / nu);
        if (!g.inside(u, v)) continue;
        SurfaceGridPoint q;
        q.face = f;
        q.u = u;
        q.v = v;
        g.pointNormal(u, v, q.p, q.n);
        grid.push_back(q);
      }
    }
  }
  return grid;
}

std::vector<ToolPath> planToolPaths(const DieModel& die, const ToolPathOptions& o) {
  if (!die.shape) {
    throw InputError(die.file + ": " + die.format +
                     " has no exact surfaces; tool paths need an IGES or STEP die");
  }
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
  std::vector<std::unique_ptr<FaceGeometry>> geometry(die.faces.size());
  std::vector<FacePlan> plans;
  for (int f : faces) {
    auto& g = geometry[static_cast<std::size_t>(f)];
    if (!g) g = std::make_unique<FaceGeometry>(die.shape->faces[static_cast<std::size_t>(f)]);
    FacePlan plan;
    plan.face = f;
    // The gap metrics across v (lines along u) and across u, shared by the rasters and the fill.
    const GapMetric metric_v = gapMetric(rasterFrame(*g, true));
    const GapMetric metric_u = gapMetric(rasterFrame(*g, false));
    try {
      switch (o.pattern) {
        case PathPattern::kZigzag:
          plan.passes = rasterPasses(*g, metric_v, metric_u, o, true);
          finishRasters(die, *g, f, o, plan.passes);
          break;
        case PathPattern::kOneway:
          plan.passes = rasterPasses(*g, metric_v, metric_u, o, false);
          finishRasters(die, *g, f, o, plan.passes);
          break;
        case PathPattern::kContour:
          plan.passes = contourPasses(*g, o);
          break;
        case PathPattern::kSpiral:
          plan.passes = spiralPasses(*g, o);
          break;
      }
    } catch (const Standard_Failure& e) {
      throw InputError(die.file + ": face " + std::to_string(f) +
                       ": surface evaluation failed: " + e.GetMessageString());
    }
    try {
      fillUncovered(*g, metric_v, metric_u, o, plan.passes);
    } catch (const Standard_Failure& e) {
      throw InputError(die.file + ": face " + std::to_string(f) +
                       ": surface evaluation failed: " + e.GetMessageString());
    }
    plan.passes.erase(std::remove_if(plan.passes.begin(), plan.passes.end(),
                                     [](const Pass& p) { return p.empty(); }),
                      plan.passes.end());
    if (!plan.passes.empty()) plans.push_back(std::move(plan));
  }
  const Vec3 home(die.bounds.center().x(), die.bounds.center().y(),
                  die.bounds.max().z() + o.approach_height_m);
  if (o.order_faces) orderPlans(plans, home);
  const double safe_z = die.bounds.max().z() + o.approach_height_m;
  std::vector<ToolPath> paths;
  for (const FacePlan& plan : plans) {
    const ToolPathPoint* previous = paths.empty() ? nullptr : &paths.back().points.back();
    paths.push_back(assemble(*geometry[static_cast<std::size_t>(plan.face)], plan, o, o.pattern,
                             previous, safe_z));
  }
  return paths;
}

DieModel importScenarioDie(const Scenario& scenario, const CadImportOptions& options) {
  if (scenario.cell.die.cad_file.empty()) {
    throw InputError(scenario.file + ": the scenario names no die file");
  }
  CadImportOptions o = options;
  if (!o.unit_if_unstated) o.unit_if_unstated = scenario.cell.die.unit;
  return importDie(scenario.cell.die.cad_file, o);
}

ToolPathOptions toolPathOptions(const Scenario& scenario) {
  ToolPathOptions o;
  const ProcessParams& p = scenario.process;
  o.pattern = p.pattern;
  o.faces = p.faces;
  o.step_over_m = p.step_over_m;
  o.spacing_m = p.spacing_m;
  o.approach_height_m = p.approach_height_m;
  o.feed_m_per_s = p.feed_rate_m_per_s;
  o.tip_radius_m = scenario.cell.tool.tip_radius_m;
  o.max_tilt_rad = p.max_tool_tilt_rad;
  // The lean towards the robot: the base's horizontal direction from the die, in the die frame.
  const Iso3 X_DB = scenario.cell.die.X_WD.inverse() * scenario.cell.robot.X_WB;
  Vec3 toward = X_DB.translation();
  toward.z() = 0.0;
  if (toward.norm() > 1e-9 && p.tool_lean_rad != 0.0) {
    o.tilt_axis = (std::cos(p.tool_lean_rad) * -Vec3::UnitZ() +
                   std::sin(p.tool_lean_rad) * toward.normalized())
                      .normalized();
  }
  if (o.max_tilt_rad > 0.0 && scenario.cell.tool.tip_shape != TipShape::kSphere) {
    throw InputError(scenario.file + ": process.max_tool_tilt: a disc tip must stand on the " +
                     "surface normal; only a ball tip may lean");
  }
  return o;
}

std::vector<ToolPath> planScenarioToolPaths(const Scenario& scenario, const DieModel& die) {
  std::vector<ToolPath> paths = planToolPaths(die, toolPathOptions(scenario));
  transformToolPaths(paths, scenario.cell.die.X_WD);
  return paths;
}

}  // namespace props
