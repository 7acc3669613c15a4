#include "twin/toolpath/level_curves.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace props::toolpath {

// Level sets of a scalar field sampled on a regular (nu+1) x (nv+1) grid over the face's
// parameter rectangle, by marching squares; crossings are shared by neighbouring cells, so the
// segments chain into curves exactly.
std::vector<UvCurve> levelCurves(const std::vector<double>& field, int nu, int nv, double level,
                                 const SurfacePatch& f) {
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
std::vector<Pass> curvePasses(const SurfacePatch& f, const UvCurve& c, double spacing,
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

double signedArea(const UvCurve& c) {
  double a = 0.0;
  for (std::size_t k = 0; k < c.uv.size(); ++k) {
    const UvPoint& p = c.uv[k];
    const UvPoint& q = c.uv[(k + 1) % c.uv.size()];
    a += p.u * q.v - q.u * p.v;
  }
  return 0.5 * a;
}

}  // namespace props::toolpath
