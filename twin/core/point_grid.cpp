#include "twin/core/point_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "twin/core/error.h"

namespace props {

PointGrid::PointGrid(std::vector<Vec3> points, double cell)
    : points_(std::move(points)), cell_(cell) {
  PROPS_DEMAND(cell > 0.0);
  for (std::size_t n = 0; n < points_.size(); ++n) {
    const Vec3& p = points_[n];
    cells_[key(static_cast<std::int64_t>(std::floor(p.x() / cell_)),
               static_cast<std::int64_t>(std::floor(p.y() / cell_)),
               static_cast<std::int64_t>(std::floor(p.z() / cell_)))]
        .push_back(static_cast<int>(n));
  }
}

std::int64_t PointGrid::key(std::int64_t i, std::int64_t j, std::int64_t k) const {
  // 21 bits per axis: cells within +-1e6 of the origin, far more than a cell holds.
  const std::int64_t m = (1 << 21) - 1;
  return ((i & m) << 42) | ((j & m) << 21) | (k & m);
}

int PointGrid::nearest(const Vec3& q, double max_distance, double* distance) const {
  const std::int64_t ci = static_cast<std::int64_t>(std::floor(q.x() / cell_));
  const std::int64_t cj = static_cast<std::int64_t>(std::floor(q.y() / cell_));
  const std::int64_t ck = static_cast<std::int64_t>(std::floor(q.z() / cell_));
  const std::int64_t shells = static_cast<std::int64_t>(std::ceil(max_distance / cell_)) + 1;
  int best = -1;
  double best_d2 = max_distance * max_distance;
  for (std::int64_t s = 0; s <= shells; ++s) {
    // A point in shell s is at least (s - 1) cells away.
    if (best >= 0 && static_cast<double>(s - 1) * cell_ > std::sqrt(best_d2)) break;
    for (std::int64_t i = ci - s; i <= ci + s; ++i) {
      for (std::int64_t j = cj - s; j <= cj + s; ++j) {
        // Only the shell's surface: all of k on its side faces, the two ends elsewhere.
        const bool side = std::abs(i - ci) == s || std::abs(j - cj) == s;
        const std::int64_t k_step = side || s == 0 ? 1 : 2 * s;
        for (std::int64_t k = ck - s; k <= ck + s; k += k_step) {
          const auto it = cells_.find(key(i, j, k));
          if (it == cells_.end()) continue;
          for (int n : it->second) {
            const double d2 = (points_[static_cast<std::size_t>(n)] - q).squaredNorm();
            if (d2 <= best_d2) {
              best_d2 = d2;
              best = n;
            }
          }
        }
      }
    }
  }
  if (distance)
    *distance = best >= 0 ? std::sqrt(best_d2) : std::numeric_limits<double>::infinity();
  return best;
}

bool PointGrid::anyWithin(const Vec3& q, double radius) const {
  const double r2 = radius * radius;
  const std::int64_t reach = static_cast<std::int64_t>(std::ceil(radius / cell_));
  const std::int64_t ci = static_cast<std::int64_t>(std::floor(q.x() / cell_));
  const std::int64_t cj = static_cast<std::int64_t>(std::floor(q.y() / cell_));
  const std::int64_t ck = static_cast<std::int64_t>(std::floor(q.z() / cell_));
  for (std::int64_t i = ci - reach; i <= ci + reach; ++i) {
    for (std::int64_t j = cj - reach; j <= cj + reach; ++j) {
      for (std::int64_t k = ck - reach; k <= ck + reach; ++k) {
        const auto it = cells_.find(key(i, j, k));
        if (it == cells_.end()) continue;
        for (int n : it->second) {
          if ((points_[static_cast<std::size_t>(n)] - q).squaredNorm() <= r2) return true;
        }
      }
    }
  }
  return false;
}

}  // namespace props
