#include "twin/core/trajectory.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace props {

MoveKind segmentKind(MoveKind from, MoveKind to) {
  if (from == MoveKind::kPolish && to == MoveKind::kPolish) return MoveKind::kPolish;
  if (to == MoveKind::kPolish) return MoveKind::kApproach;
  if (from == MoveKind::kPolish) return MoveKind::kRetract;
  return from;
}

Mat3 alignAxis(const Mat3& R_WC_ref, const Vec3& axis_C, const Vec3& axis_W) {
  const Vec3 from_W = (R_WC_ref * axis_C).normalized();
  const Quat turn = Quat::FromTwoVectors(from_W, axis_W.normalized());
  return turn.toRotationMatrix() * R_WC_ref;
}

namespace {

struct Builder {
  const RobotModel& robot;
  const TrajectoryOptions& options;
  IkSolver ik;
  Iso3 X_BW;
  Iso3 X_CF;  // flange in the TCP frame
  Trajectory out;
  Eigen::VectorXd q_before;  // the solution before the last, for the predictor
  bool have_before = false;

  Builder(const RobotModel& r, const Workcell& cell, const TrajectoryOptions& o)
      : robot(r), options(o), ik(r.chain) {
    X_BW = cell.robot.X_WB.inverse();
    X_CF = (cell.tool.X_FT * cell.tool.X_TC).inverse();
  }

  Iso3 flangeInBase(const Vec3& p_WC, const Mat3& R_WC) const {
    Iso3 X_WC = Iso3::Identity();
    X_WC.linear() = R_WC;
    X_WC.translation() = p_WC;
    return X_BW * X_WC * X_CF;
  }

  void fail(const TrajectoryKnot& where, const IkResult& r) {
    std::ostringstream m;
    m << "path " << where.path << " point " << where.point << " (" << toString(where.kind)
      << ", pass " << where.pass << "): IK " << toString(r.status) << ", position error "
      << r.position_error_m << " m";
    out.failure = m.str();
  }

  // Moves from the last knot to (p, R) in steps no longer than the options allow.
  bool moveTo(const Vec3& p_WC, const Mat3& R_WC, double feed, TrajectoryKnot info) {
    const TrajectoryKnot& last = out.knots.back();
    const Vec3 p0 = last.X_WC.translation();
    const Quat r0(last.X_WC.linear()), r1(R_WC);
    const double distance = (p_WC - p0).norm();
    const double angle = r0.angularDistance(r1);
    const int n = std::max(1, static_cast<int>(std::ceil(std::max(distance / options.max_step_m,
                                                                  angle / options.max_step_rad))));
    for (int j = 1; j <= n; ++j) {
      const double s = static_cast<double>(j) / n;
      TrajectoryKnot k = info;
      k.X_WC.linear() = r0.slerp(s, r1).toRotationMatrix();
      k.X_WC.translation() = p0 + s * (p_WC - p0);
      const Eigen::VectorXd& q_prev = out.knots.back().q;
      const IkResult r = ik.solveStep(flangeInBase(k.X_WC.translation(), k.X_WC.linear()), q_prev,
                                      options.ik, have_before ? &q_before : nullptr);
      if (!r.ok) {
        fail(info, r);
        return false;
      }
      // The step takes its feed time, or longer where a joint would pass its speed limit.
      double dt = distance / n / feed;
      for (int i = 0; i < robot.chain.dof(); ++i) {
        const double v = robot.chain.joints[i].limits.velocity * options.joint_speed_fraction;
        if (v > 0.0) dt = std::max(dt, std::abs(r.q[i] - q_prev[i]) / v);
      }
      dt = std::max(dt, 1e-6);
      k.q = r.q;
      k.t_s = out.knots.back().t_s + dt;
      q_before = q_prev;
      have_before = true;
      out.knots.push_back(std::move(k));
    }
    return true;
  }
};

}  // namespace

Trajectory buildTrajectory(const RobotModel& robot, const Workcell& cell,
                           const std::vector<ToolPath>& paths_W, const Eigen::VectorXd& seed,
                           const TrajectoryOptions& options) {
  Builder b(robot, cell, options);
  const Tool& tool = cell.tool;
  const Vec3 axis_C = (tool.X_TC.linear().transpose() * tool.compliance.axis_T).normalized();
  const double centre_offset =
      options.points_at_tip_centre && tool.tip_shape == TipShape::kSphere ? tool.tip_radius_m : 0;
  Mat3 R_WC =
      (cell.robot.X_WB * forwardKinematics(robot.chain, seed) * tool.X_FT * tool.X_TC).linear();
  bool first = true;
  int global = 0;
  MoveKind previous_kind = MoveKind::kLink;
  for (std::size_t pi = 0; pi < paths_W.size(); ++pi) {
    const auto& points = paths_W[pi].points;
    for (std::size_t i = 0; i < points.size(); ++i, ++global) {
      const ToolPathPoint& pt = points[i];
      const Vec3 axis_W = pt.axis_W.normalized();
      const double depth = pt.kind == MoveKind::kPolish ? options.press_depth_m : 0.0;
      const Vec3 p_WC = pt.p_W + (centre_offset + depth) * axis_W;
      R_WC = alignAxis(R_WC, axis_C, axis_W);  // parallel transport of the roll
      TrajectoryKnot info;
      info.path = static_cast<int>(pi);
      info.point = static_cast<int>(i);
      info.global_point = global;
      info.pass = pt.pass;
      info.kind = first ? pt.kind : segmentKind(previous_kind, pt.kind);
      previous_kind = pt.kind;
      if (first) {
        const IkResult r = b.ik.solve(b.flangeInBase(p_WC, R_WC), seed, options.ik);
        if (!r.ok) {
          b.fail(info, r);
          return b.out;
        }
        info.q = r.q;
        info.X_WC.linear() = R_WC;
        info.X_WC.translation() = p_WC;
        b.out.knots.push_back(info);
        info.t_s = options.dwell_s;  // held still while the arm settles
        b.out.knots.push_back(info);
        first = false;
        continue;
      }
      const double feed = pt.feed_m_per_s > 0.0 ? pt.feed_m_per_s : options.default_feed_m_per_s;
      if (!b.moveTo(p_WC, R_WC, feed, info)) return b.out;
    }
  }
  if (b.out.knots.empty()) {
    b.out.failure = "no tool path points";
    return b.out;
  }
  TrajectoryKnot end = b.out.knots.back();
  end.t_s += options.dwell_s;
  b.out.knots.push_back(end);
  b.out.ok = true;
  return b.out;
}

std::size_t sampleTrajectory(const Trajectory& trajectory, double t, std::size_t hint,
                             Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  const auto& k = trajectory.knots;
  std::size_t i = std::max<std::size_t>(hint, 1);
  while (i < k.size() && k[i].t_s <= t) ++i;
  if (i >= k.size()) {
    q = k.back().q;
    qd.setZero(q.size());
    return k.size();
  }
  if (t <= k[0].t_s) {
    q = k[0].q;
    qd.setZero(q.size());
    return 1;
  }
  const double span = k[i].t_s - k[i - 1].t_s;
  const double s = (t - k[i - 1].t_s) / span;
  q = k[i - 1].q + s * (k[i].q - k[i - 1].q);
  qd = (k[i].q - k[i - 1].q) / span;
  return i;
}

}  // namespace props
