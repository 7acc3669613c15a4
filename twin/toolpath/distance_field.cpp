#include "twin/toolpath/distance_field.h"

#include <algorithm>
#include <cmath>

#include "twin/core/point_grid.h"
#include "twin/toolpath/raster_frame.h"

namespace props::toolpath {

DistanceField distanceField(const SurfacePatch& f, double resolution) {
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

}  // namespace props::toolpath
