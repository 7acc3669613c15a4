#pragma once
// Nearest-point queries on a fixed set of points: a uniform hash grid, searched shell by shell.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "twin/core/geometry.h"

namespace props {

class PointGrid {
 public:
  // `cell` is the grid's cell size: about the query radius of typical use.
  PointGrid(std::vector<Vec3> points, double cell);

  // Index of the point nearest to q and its distance; -1 when the grid is empty or no point is
  // within `max_distance`.
  int nearest(const Vec3& q, double max_distance, double* distance = nullptr) const;

  // True when some point lies within `radius` of q.
  bool anyWithin(const Vec3& q, double radius) const;

  const std::vector<Vec3>& points() const { return points_; }

 private:
  std::int64_t key(std::int64_t i, std::int64_t j, std::int64_t k) const;
  std::vector<Vec3> points_;
  double cell_;
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
};

}  // namespace props
