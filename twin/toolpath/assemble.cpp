#include "twin/toolpath/assemble.h"

#include <algorithm>
#include <cmath>

#include "twin/toolpath/plan.h"
#include "twin/toolpath/tool_axis.h"

namespace props::toolpath {

void reversePlan(FacePlan& plan) {
  std::reverse(plan.passes.begin(), plan.passes.end());
  for (Pass& p : plan.passes) std::reverse(p.begin(), p.end());
}

namespace {

ToolPathPoint pathPoint(const Vec3& p, const SurfacePoint& at, const Vec3& axis, MoveKind kind,
                        int pass, double feed) {
  ToolPathPoint q;
  q.p_P = p;
  q.n_P = at.n;
  q.axis_P = axis;
  q.kind = kind;
  q.pass = pass;
  q.feed_m_per_s = feed;
  return q;
}

// Can the tool go from the end of one pass to the start of the next along the surface? When the
// straight parameter-plane segment between them stays inside the face and is short.
bool surfaceLink(const SurfacePatch& f, const SurfacePoint& a, const SurfacePoint& b,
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

}  // namespace

ToolPath assemble(const SurfacePatch& f, const FacePlan& plan, const ToolPathOptions& o,
                  const PatternSpec& pattern, const ToolPathPoint* previous, double safe_z) {
  ToolPath path;
  path.face_index = plan.face;
  path.pattern = pattern.name;
  const double h = o.approach_height_m, feed = o.feed_m_per_s;
  const SurfacePoint& first = plan.passes.front().front();
  if (previous) {
    // From the previous face: over the die at the safe height.
    const Vec3 up = Vec3(previous->p_P.x(), previous->p_P.y(), std::max(safe_z, previous->p_P.z()));
    const Vec3 above = first.p + h * first.n;
    const Vec3 down = Vec3(above.x(), above.y(), std::max(safe_z, above.z()));
    path.points.push_back(pathPoint(up, first, previous->axis_P, MoveKind::kLink, 0, feed));
    path.points.push_back(pathPoint(down, first, -first.n, MoveKind::kLink, 0, feed));
  }
  const bool lift_always = pattern.lift_between_passes;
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
  setToolAxes(path, o);
  return path;
}

}  // namespace props::toolpath

namespace props {

void setToolAxes(ToolPath& path, const ToolPathOptions& o) {
  using toolpath::limitTilt;
  using toolpath::toolAxis;
  // Lead and tilt from the direction of travel along each run in contact; the moves onto and off
  // the surface keep the axis the tool has in contact.
  auto& pts = path.points;
  for (ToolPathPoint& p : pts) p.axis_P = -p.n_P;
  if (o.lead_rad != 0.0 || o.tilt_rad != 0.0) {
    auto polish = [&](std::size_t i) { return pts[i].kind == MoveKind::kPolish; };
    std::vector<Vec3> axes(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!polish(i)) continue;
      const std::size_t a = i > 0 && polish(i - 1) ? i - 1 : i;
      const std::size_t b = i + 1 < pts.size() && polish(i + 1) ? i + 1 : i;
      axes[i] = toolAxis(pts[i].n_P, pts[b].p_P - pts[a].p_P, o.lead_rad, o.tilt_rad);
    }
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (polish(i)) pts[i].axis_P = axes[i];
    }
  }
  if (o.max_tilt_rad > 0.0) {
    const Vec3 down = o.tilt_axis.normalized();
    for (ToolPathPoint& p : pts) p.axis_P = limitTilt(p.axis_P, down, o.max_tilt_rad);
  }
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (pts[i].kind == MoveKind::kApproach && i + 1 < pts.size()) pts[i].axis_P = pts[i + 1].axis_P;
    if (pts[i].kind == MoveKind::kRetract && i > 0) pts[i].axis_P = pts[i - 1].axis_P;
  }
}

}  // namespace props
