#include "twin/toolpath/surface_point.h"

#include <algorithm>

namespace props::toolpath {

SurfacePoint evaluate(const SurfacePatch& f, double u, double v) {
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

}  // namespace props::toolpath
