#include "twin/core/die.h"

#include <algorithm>
#include <cmath>

#include "twin/core/error.h"
#include "twin/core/point_grid.h"

namespace props {

std::vector<double> faceCoverage(const DieModel& die, const std::vector<ToolPath>& paths,
                                 const std::vector<int>& faces, double radius) {
  PROPS_DEMAND(radius > 0.0);
  std::vector<double> coverage;
  coverage.reserve(faces.size());
  for (int face : faces) {
    PROPS_DEMAND(face >= 0 && face < static_cast<int>(die.faces.size()));
    std::vector<Vec3> polish;
    for (const ToolPath& path : paths) {
      if (path.face_index != face) continue;
      for (const ToolPathPoint& p : path.points) {
        if (p.kind == MoveKind::kPolish) polish.push_back(p.p_P);
      }
    }
    const PointGrid grid(std::move(polish), radius);
    const DieFace& f = die.faces[static_cast<std::size_t>(face)];
    double covered = 0.0, total = 0.0;
    for (int t = f.first_triangle; t < f.first_triangle + f.triangle_count; ++t) {
      const Eigen::Vector3i& tri = die.mesh.triangles[static_cast<std::size_t>(t)];
      Vec3 a = die.mesh.vertices[static_cast<std::size_t>(tri[0])];
      Vec3 b = die.mesh.vertices[static_cast<std::size_t>(tri[1])];
      Vec3 c = die.mesh.vertices[static_cast<std::size_t>(tri[2])];
      // Sampled from the vertex opposite the longest edge, along its two shorter edges at most
      // h apart: the count follows the area, also for slivers.
      const double ab = (b - a).norm(), bc = (c - b).norm(), ca = (a - c).norm();
      if (ab >= bc && ab >= ca) {
        std::swap(a, c);  // c is opposite ab
      } else if (ca >= ab && ca >= bc) {
        std::swap(a, b);  // b is opposite ca
      }
      const double area = 0.5 * (b - a).cross(c - a).norm();
      if (!(area > 0.0)) continue;
      const double h = radius / 3.0;
      const int n1 = std::max(1, static_cast<int>(std::ceil((b - a).norm() / h)));
      const int n2 = std::max(1, static_cast<int>(std::ceil((c - a).norm() / h)));
      std::vector<Vec3> samples;
      for (int i = 0; i < n1; ++i) {
        for (int j = 0; j < n2; ++j) {
          const double s = (i + 0.5) / n1, r = (j + 0.5) / n2;
          if (s + r <= 1.0) samples.push_back(a + s * (b - a) + r * (c - a));
        }
      }
      if (samples.empty()) samples.push_back((a + b + c) / 3.0);
      const double w = area / static_cast<double>(samples.size());
      for (const Vec3& q : samples) {
        total += w;
        if (grid.anyWithin(q, radius)) covered += w;
      }
    }
    coverage.push_back(total > 0.0 ? covered / total : 0.0);
  }
  return coverage;
}

}  // namespace props
