#include "twin/core/tool_path.h"

#include <set>
#include <utility>

namespace props {

ToolPathStats toolPathStats(const std::vector<ToolPath>& paths) {
  ToolPathStats s;
  std::set<std::pair<std::size_t, int>> passes;
  const ToolPathPoint* previous = nullptr;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    for (const ToolPathPoint& p : paths[i].points) {
      ++s.points;
      if (p.kind == MoveKind::kPolish) {
        ++s.polish_points;
        passes.insert({i, p.pass});
      }
      if (previous) {
        const double d = (p.p_W - previous->p_W).norm();
        s.length_m += d;
        if (p.kind == MoveKind::kPolish && previous->kind == MoveKind::kPolish) {
          s.polish_length_m += d;
        } else {
          s.air_length_m += d;
        }
      }
      previous = &p;
    }
  }
  s.passes = static_cast<int>(passes.size());
  return s;
}

void transformToolPaths(std::vector<ToolPath>& paths, const Iso3& X) {
  for (ToolPath& path : paths) {
    for (ToolPathPoint& p : path.points) {
      p.p_W = X * p.p_W;
      p.axis_W = X.linear() * p.axis_W;
      p.n_W = X.linear() * p.n_W;
    }
  }
}

}  // namespace props
