#include "twin/core/tool_path.h"

#include <stdexcept>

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
        const double d = (p.p_P - previous->p_P).norm();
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

template <>
const std::vector<std::pair<PathFrame, const char*>>& enumNames<PathFrame>() {
  static const std::vector<std::pair<PathFrame, const char*>> t = {{PathFrame::kDie, "die"},
                                                                   {PathFrame::kWorld, "world"}};
  return t;
}

const char* toString(PathFrame frame) {
  return enumName(frame);
}

void transformToolPaths(std::vector<ToolPath>& paths, const Iso3& X, PathFrame to) {
  for (ToolPath& path : paths) {
    if (path.frame == to) {
      throw std::invalid_argument(std::string("tool path already in the ") + toString(to) +
                                  " frame");
    }
    path.frame = to;
    for (ToolPathPoint& p : path.points) {
      p.p_P = X * p.p_P;
      p.axis_P = X.linear() * p.axis_P;
      p.n_P = X.linear() * p.n_P;
    }
  }
}

std::vector<ToolPath> toolPathsInWorld(std::vector<ToolPath> paths_D, const Iso3& X_WD) {
  transformToolPaths(paths_D, X_WD, PathFrame::kWorld);
  return paths_D;
}

}  // namespace props
