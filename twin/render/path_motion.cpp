#include "twin/render/path_motion.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace props {
namespace {

// The rotation whose z is `axis`, with x as close as possible to `x_hint`.
Mat3 frameAlong(const Vec3& axis, const Vec3& x_hint) {
  const Vec3 z = axis.normalized();
  Vec3 x = x_hint - x_hint.dot(z) * z;
  if (x.norm() < 1e-6) x = z.unitOrthogonal();
  x.normalize();
  Mat3 R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

}  // namespace

std::vector<double> pathTimes(const std::vector<ToolPath>& paths, double default_feed_m_per_s) {
  std::vector<double> t;
  const ToolPathPoint* prev = nullptr;
  for (const ToolPath& path : paths) {
    for (const ToolPathPoint& pt : path.points) {
      if (!prev) {
        t.push_back(0.0);
      } else {
        const double feed = pt.feed_m_per_s > 0.0 ? pt.feed_m_per_s : default_feed_m_per_s;
        t.push_back(t.back() + (pt.p_W - prev->p_W).norm() / feed);
      }
      prev = &pt;
    }
  }
  return t;
}

Motion followToolPaths(IkSolver& ik, const Workcell& cell, const std::vector<ToolPath>& paths_P,
                       const Iso3& X_WP, const Eigen::VectorXd& seed,
                       const std::vector<double>& force_n, const MotionOptions& options) {
  if (!(options.fps > 0.0) || !(options.default_feed_m_per_s > 0.0)) {
    throw std::invalid_argument("expected a positive frame rate and feed");
  }
  std::vector<const ToolPathPoint*> points;
  for (const ToolPath& path : paths_P) {
    for (const ToolPathPoint& pt : path.points) points.push_back(&pt);
  }
  if (!force_n.empty() && force_n.size() != points.size()) {
    throw std::invalid_argument("expected " + std::to_string(points.size()) +
                                " force values, got " + std::to_string(force_n.size()));
  }
  Motion motion;
  motion.point_count = static_cast<int>(points.size());
  if (points.empty()) return motion;
  const std::vector<double> t = pathTimes(paths_P, options.default_feed_m_per_s);
  motion.duration_s = t.back();

  // Flange target from a tool-centre target: X_BF = X_BW X_WC X_CT X_TF.
  const Iso3 X_BW = cell.robot.X_WB.inverse();
  const Iso3 X_CF = (cell.tool.X_FT * cell.tool.X_TC).inverse();
  const Iso3 X_BF_home = forwardKinematics(ik.chain(), seed);
  Vec3 x_W = (cell.robot.X_WB * X_BF_home * cell.tool.X_FT * cell.tool.X_TC).linear().col(0);

  const int frames = static_cast<int>(std::floor(motion.duration_s * options.fps)) + 1;
  motion.frames.reserve(frames);
  Eigen::VectorXd q = seed, q_before = seed;
  std::size_t k = 0;  // the segment [k, k + 1] holding the sample
  for (int f = 0; f < frames; ++f) {
    const double time = std::min(f / options.fps, motion.duration_s);
    while (k + 1 < points.size() && t[k + 1] <= time) ++k;
    const ToolPathPoint& a = *points[k];
    const ToolPathPoint& b = *points[std::min(k + 1, points.size() - 1)];
    const double span = k + 1 < points.size() ? t[k + 1] - t[k] : 0.0;
    const double s = span > 0.0 ? (time - t[k]) / span : 0.0;
    const Vec3 p_W = X_WP * (a.p_W + s * (b.p_W - a.p_W));
    const Vec3 axis_W = X_WP.linear() * (a.axis_W + s * (b.axis_W - a.axis_W));
    Iso3 X_WC = Iso3::Identity();
    X_WC.linear() = frameAlong(axis_W, x_W);
    X_WC.translation() = p_W;
    x_W = X_WC.linear().col(0);
    const Iso3 X_BF = X_BW * X_WC * X_CF;

    IkResult r = f == 0 ? ik.solve(X_BF, q, options.ik)
                        : ik.solveStep(X_BF, q, options.ik, f >= 2 ? &q_before : nullptr);
    MotionFrame frame;
    if (!r.ok && f > 0) {
      // Off the branch the path was on (or lost by the continuation): any branch, nearest the
      // joints before. The robot jumps there; the frame says so.
      r = ik.solve(X_BF, q, options.ik);
      frame.branch_change = r.ok;
      if (r.ok) ++motion.branch_changes;
    }
    frame.t_s = time;
    frame.point_index = static_cast<int>(k);
    frame.ik_ok = r.ok;
    if (r.ok) {
      q_before = q;
      q = r.q;
    } else {
      ++motion.ik_failures;
    }
    frame.q = q;
    if (!force_n.empty()) frame.force_n = force_n[k];
    motion.frames.push_back(std::move(frame));
  }
  return motion;
}

}  // namespace props
