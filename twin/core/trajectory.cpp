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

  int failure_point = -1, failure_pass = 0;

  void fail(const TrajectoryKnot& where, const IkResult& r) {
    failure_point = where.global_point;
    failure_pass = where.pass;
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
  int global = 0;
  for (std::size_t pi = 0; pi < paths_W.size(); ++pi) {
    const auto& points = paths_W[pi].points;
    // A path the arm cannot follow is left out whole; the arm goes on to the next one.
    const std::size_t knots_before = b.out.knots.size();
    const Mat3 R_before = R_WC;
    MoveKind previous_kind = MoveKind::kLink;
    bool ok = true;
    for (std::size_t i = 0; i < points.size() && ok; ++i) {
      const ToolPathPoint& pt = points[i];
      const Vec3 axis_W = pt.axis_W.normalized();
      const double depth = pt.kind == MoveKind::kPolish ? options.press_depth_m : 0.0;
      const Vec3 p_WC = pt.p_W + (centre_offset + depth) * axis_W;
      R_WC = alignAxis(R_WC, axis_C, axis_W);  // parallel transport of the roll
      TrajectoryKnot info;
      info.path = static_cast<int>(pi);
      info.point = static_cast<int>(i);
      info.global_point = global + static_cast<int>(i);
      info.pass = pt.pass;
      info.kind = i == 0 ? MoveKind::kLink : segmentKind(previous_kind, pt.kind);
      previous_kind = pt.kind;
      if (i > 0) {
        const double feed = pt.feed_m_per_s > 0.0 ? pt.feed_m_per_s : options.default_feed_m_per_s;
        ok = b.moveTo(p_WC, R_WC, feed, info);
        continue;
      }
      // A path's first point: solved nearest the arm's last pose (or the seed), reached by a
      // joint-space move timed by the joints' speed limits, held still at the very start.
      const bool start = b.out.knots.empty();
      const Eigen::VectorXd& from = start ? seed : b.out.knots.back().q;
      const IkResult r = b.ik.solve(b.flangeInBase(p_WC, R_WC), from, options.ik);
      if (!r.ok) {
        b.fail(info, r);
        ok = false;
        continue;
      }
      info.q = r.q;
      info.X_WC.linear() = R_WC;
      info.X_WC.translation() = p_WC;
      b.have_before = false;
      if (start) {
        b.out.knots.push_back(info);
        info.t_s = options.dwell_s;
      } else {
        // Eased, so its peak speed (1.5 x the mean) stays at the joints' speed fraction.
        double dt = 1e-3;
        for (int k = 0; k < robot.chain.dof(); ++k) {
          const double v = robot.chain.joints[k].limits.velocity * options.joint_speed_fraction;
          if (v > 0.0) dt = std::max(dt, 1.5 * std::abs(r.q[k] - from[k]) / v);
        }
        info.t_s = b.out.knots.back().t_s + dt;
        info.eased = true;
        b.out.knots.push_back(info);
        info.eased = false;
        info.t_s += options.settle_s;
      }
      b.out.knots.push_back(info);
    }
    if (!ok) {
      b.out.knots.resize(knots_before);
      R_WC = R_before;
      b.have_before = false;
      b.out.skipped.push_back(
          {static_cast<int>(pi), b.failure_point, b.failure_pass, b.out.failure});
      b.out.failure.clear();
    }
    global += static_cast<int>(points.size());
  }
  if (b.out.knots.empty()) {
    b.out.failure = paths_W.empty()
                        ? "no tool path points"
                        : "the robot can follow none of the " + std::to_string(paths_W.size()) +
                              " tool paths" +
                              (b.out.skipped.empty() ? std::string()
                                                     : " (first: " + b.out.skipped[0].reason + ")");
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
  if (k[i].eased) {
    q = k[i - 1].q + (s * s * (3.0 - 2.0 * s)) * (k[i].q - k[i - 1].q);
    qd = (6.0 * s * (1.0 - s) / span) * (k[i].q - k[i - 1].q);
    return i;
  }
  q = k[i - 1].q + s * (k[i].q - k[i - 1].q);
  qd = (k[i].q - k[i - 1].q) / span;
  return i;
}

}  // namespace props
