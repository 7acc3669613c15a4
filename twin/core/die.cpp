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
        if (p.kind == MoveKind::kPolish) polish.push_back(p.p_W);
      }
    }
    const PointGrid grid(std::move(polish), radius);
    const DieFace& f = die.faces[static_cast<std::size_t>(face)];
    double covered = 0.0, total = 0.0;
    for (int t = f.first_triangle; t < f.first_triangle + f.triangle_count; ++t) {
      const Eigen::Vector3i& tri = die.mesh.triangles[static_cast<std::size_t>(t)];
      const Vec3& a = die.mesh.vertices[static_cast<std::size_t>(tri[0])];
      const Vec3& b = die.mesh.vertices[static_cast<std::size_t>(tri[1])];
      const Vec3& c = die.mesh.vertices[static_cast<std::size_t>(tri[2])];
      const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
      const int m = std::max(1, static_cast<int>(std::ceil(longest / (radius / 3.0))));
      const double area = 0.5 * (b - a).cross(c - a).norm() / (m * m);
      // The m^2 sub-triangles of a regular subdivision, each sampled at its centroid.
      for (int i = 0; i < m; ++i) {
        for (int j = 0; i + j < m; ++j) {
          for (int up = 0; up < 2; ++up) {
            if (up && i + j + 1 >= m) continue;
            const double s = up ? (i + 2.0 / 3.0) : (i + 1.0 / 3.0);
            const double r = up ? (j + 2.0 / 3.0) : (j + 1.0 / 3.0);
            const Vec3 q = a + (s / m) * (b - a) + (r / m) * (c - a);
            total += area;
            if (grid.anyWithin(q, radius)) covered += area;
          }
        }
      }
    }
    coverage.push_back(total > 0.0 ? covered / total : 0.0);
  }
  return coverage;
}

}  // namespace props
