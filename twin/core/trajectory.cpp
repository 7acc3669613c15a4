#include "twin/core/trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

Vec3 commandedTcp(const Tool& tool, const TrajectoryOptions& options, const ToolPathPoint& pt,
                  const Vec3& axis_W) {
  const bool ball = tool.tip_shape == TipShape::kSphere;
  const double centre_offset = options.points_at_tip_centre && ball ? tool.tip_radius_m : 0;
  const double ball_radius = !options.points_at_tip_centre && ball ? tool.tip_radius_m : 0;
  const double depth = pt.kind == MoveKind::kPolish ? options.press_depth_m : 0.0;
  return pt.p_P + ball_radius * pt.n_P.normalized() +
         (ball_radius + centre_offset + depth) * axis_W;
}

double easedMoveTime(const KinematicChain& chain, const TrajectoryOptions& options,
                     const Eigen::VectorXd& delta) {
  double dt = 1e-3;
  for (int k = 0; k < chain.dof(); ++k) {
    const double v = chain.joints[k].limits.velocity * options.joint_speed_fraction;
    if (!(v > 0.0)) continue;
    const double d = std::abs(delta[k]);
    dt = std::max(dt, 1.5 * d / v);
    if (options.accel_time_s > 0.0)
      dt = std::max(dt, std::sqrt(6.0 * d * options.accel_time_s / v));
  }
  return dt;
}

namespace {

struct Builder {
  const RobotModel& robot;
  const TrajectoryOptions& options;
  IkSolver ik;
  Iso3 X_WB, X_BW;
  Iso3 X_CF, X_FC;  // flange in the TCP frame, and the TCP in the flange frame
  Vec3 axis_C;      // the tool's compliance axis in the TCP frame
  Trajectory out;
  Eigen::VectorXd q_before;  // the solution before the last, for the predictor
  bool have_before = false;

  Builder(const RobotModel& r, const Workcell& cell, const TrajectoryOptions& o)
      : robot(r), options(o), ik(r.chain) {
    X_WB = cell.robot.X_WB;
    X_BW = X_WB.inverse();
    X_FC = cell.tool.X_FC();
    X_CF = X_FC.inverse();
    axis_C = cell.tool.complianceAxis_C();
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
      << ", pass " << where.pass << "): " << describeIkFailure(r, ik.chain(), options.ik.tolerance);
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
      if (!step(p0, r0, p_WC, r1, static_cast<double>(j - 1) / n, static_cast<double>(j) / n,
                distance, feed, info, 0)) {
        return false;
      }
    }
    return true;
  }

  // The stretch [s0, s1] of the move from (p0, r0) to (p1, r1), the arm at s0 already. Near a
  // wrist singularity a short Cartesian step can ask the wrist for a larger turn than one IK
  // step accepts as the path's continuation: the stretch is then halved (up to
  // max_step_refinements times), so the arm passes continuously, slowed by its speed limits.
  bool step(const Vec3& p0, const Quat& r0, const Vec3& p1, const Quat& r1, double s0, double s1,
            double distance, double feed, const TrajectoryKnot& info, int depth) {
    TrajectoryKnot k = info;
    k.X_WC.linear() = r0.slerp(s1, r1).toRotationMatrix();
    k.X_WC.translation() = p0 + s1 * (p1 - p0);
    const Eigen::VectorXd q_prev = out.knots.back().q;
    IkResult r;
    bool refine = false;
    if (options.free_roll) {
      // The axis only: the arm settles the roll, and records it in the knot.
      r = ik.solveAxisStep(X_BW * k.X_WC.translation(), X_BW.linear() * k.X_WC.linear() * axis_C,
                           X_FC, axis_C, q_prev, options.ik);
      refine = !r.ok || (r.q - q_prev).cwiseAbs().maxCoeff() > kLargeJointStepRad;
      if (!refine) k.X_WC = X_WB * forwardKinematics(robot.chain, r.q) * X_FC;
    } else {
      r = ik.solveStep(flangeInBase(k.X_WC.translation(), k.X_WC.linear()), q_prev, options.ik,
                       have_before ? &q_before : nullptr);
      refine = r.status == IkStatus::kBranchChange;
    }
    if (!r.ok || refine) {
      if (refine && depth < options.max_step_refinements) {
        const double mid = 0.5 * (s0 + s1);
        return step(p0, r0, p1, r1, s0, mid, distance, feed, info, depth + 1) &&
               step(p0, r0, p1, r1, mid, s1, distance, feed, info, depth + 1);
      }
      if (r.ok) {  // still a jump after every halving: not the path's continuation
        r.ok = false;
        r.status = IkStatus::kBranchChange;
      }
      fail(info, r);
      return false;
    }
    // The step takes its feed time, or longer where a joint would pass its speed limit.
    double dt = distance * (s1 - s0) / feed;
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
    return true;
  }
};

using LinkAttempt = AirMovePlanner::Attempt;

// Appends the planned move from the arm's last knot to `to` (the pose info.X_WC): each via
// configuration a knot eased from rest to rest, then held for settle_s.
bool appendPlannedMove(Builder& b, const RobotModel& robot, const Eigen::VectorXd& to,
                       const TrajectoryKnot& info, LinkAttempt attempt, std::string& why) {
  const Eigen::VectorXd from = b.out.knots.back().q;
  const AirMovePlanner::Move move = b.options.air_moves->plan(from, to, attempt);
  if (!move.ok) {
    why = move.why;
    return false;
  }
  const std::vector<Eigen::VectorXd>& via = move.via;
  const Iso3 X_WC_end = info.X_WC;
  for (std::size_t v = 0; v < via.size(); ++v) {
    TrajectoryKnot k = info;
    k.q = via[v];
    k.eased = true;
    k.X_WC = v + 1 == via.size() ? X_WC_end : b.X_WB * forwardKinematics(robot.chain, k.q) * b.X_FC;
    k.t_s =
        b.out.knots.back().t_s + easedMoveTime(robot.chain, b.options, k.q - b.out.knots.back().q);
    b.out.knots.push_back(std::move(k));
  }
  TrajectoryKnot hold = b.out.knots.back();
  hold.eased = false;
  hold.t_s += b.options.settle_s;
  b.out.knots.push_back(std::move(hold));
  b.have_before = false;
  return true;
}

// Every knot from `first` on is free in the air (no checker: all are).
bool airFree(const Builder& b, std::size_t first) {
  if (!b.options.air_moves) return true;
  for (std::size_t k = first; k < b.out.knots.size(); ++k) {
    if (!b.options.air_moves->airFree(b.out.knots[k].q)) return false;
  }
  return true;
}

// The short lift: straight up from the last knot by link_lift_m above the higher end, the move
// (straight or planned) to the configuration above the goal, straight down onto the goal pose.
// On failure the knots are left as they were.
bool liftedMove(Builder& b, const RobotModel& robot, const Eigen::VectorXd& q_goal,
                const TrajectoryKnot& info, LinkAttempt attempt, bool along_axis,
                std::string& why) {
  const std::size_t saved = b.out.knots.size();
  auto undo = [&](const std::string& reason) {
    b.out.knots.resize(saved);
    b.have_before = false;
    why = reason;
    return false;
  };
  const TrajectoryKnot last = b.out.knots.back();
  const Vec3 p_goal = info.X_WC.translation();
  const Mat3 R_goal = info.X_WC.linear();
  const double z = std::max(last.X_WC.translation().z(), p_goal.z()) + b.options.link_lift_m;
  Vec3 p_up = last.X_WC.translation();
  p_up.z() = z;
  Vec3 p_above = p_goal;
  p_above.z() = z;
  if (along_axis) {  // back along the tool axis, the way a tool in a slot came in
    p_up = last.X_WC.translation() - b.options.link_lift_m * (last.X_WC.linear() * b.axis_C);
    p_above = p_goal - b.options.link_lift_m * (R_goal * b.axis_C);
  }
  if (!b.moveTo(p_up, last.X_WC.linear(), b.options.link_feed_m_per_s, info) ||
      !airFree(b, saved)) {
    return undo("the lift from the last point is blocked");
  }
  // Above the goal, on the goal's branch.
  IkOptions above_ik = b.options.ik;
  above_ik.config = b.ik.configOf(q_goal);
  const IkResult r = b.ik.solve(b.flangeInBase(p_above, R_goal), q_goal, above_ik);
  if (!r.ok) return undo("no configuration above the goal");
  TrajectoryKnot above = info;
  above.X_WC.translation() = p_above;
  if (!appendPlannedMove(b, robot, r.q, above, attempt, why)) return undo(why);
  const std::size_t down = b.out.knots.size();
  if (!b.moveTo(p_goal, R_goal, b.options.link_feed_m_per_s, info) || !airFree(b, down)) {
    return undo("the way down onto the goal is blocked");
  }
  b.have_before = false;
  return true;
}

// The move from the arm's last knot to q_goal (the pose info.X_WC), tried as the straight joint
// move, the short lift straight up and then back along the tool axis (each with the straight
// move between, then with it planned) and the planned move, in that order.
bool plannedMoveTo(Builder& b, const RobotModel& robot, const Eigen::VectorXd& q_goal,
                   const TrajectoryKnot& info, std::string& why) {
  const bool lift = b.options.link_lift_m > 0.0;
  if (appendPlannedMove(b, robot, q_goal, info, LinkAttempt::kStraight, why)) return true;
  for (const LinkAttempt a : {LinkAttempt::kLiftStraight, LinkAttempt::kLiftPlanned}) {
    for (const bool along_axis : {false, true}) {
      if (lift && liftedMove(b, robot, q_goal, info, a, along_axis, why)) return true;
    }
  }
  return appendPlannedMove(b, robot, q_goal, info, LinkAttempt::kPlanned, why);
}

// A path's first point with a link planner: solved from the hint (free roll) or nearest the
// arm's last pose (on `branch` when given), and reached by a planned move.
bool plannedLink(Builder& b, const RobotModel& robot, const Vec3& p_WC, Mat3& R_WC,
                 const std::optional<ArmConfig>& branch, const Eigen::VectorXd* hint,
                 TrajectoryKnot info) {
  IkResult r;
  if (hint) {
    // Free roll from the hint: the roll is what the arm settles there.
    r = b.ik.solveAxisStep(b.X_BW * p_WC, b.X_BW.linear() * R_WC * b.axis_C, b.X_FC, b.axis_C,
                           *hint, b.options.ik);
    if (r.ok) R_WC = (b.X_WB * forwardKinematics(robot.chain, r.q) * b.X_FC).linear();
  } else {
    IkOptions start_ik = b.options.ik;
    if (branch) start_ik.config = branch;
    r = b.ik.solve(b.flangeInBase(p_WC, R_WC), b.out.knots.back().q, start_ik);
  }
  if (!r.ok) {
    b.fail(info, r);
    return false;
  }
  info.X_WC.linear() = R_WC;
  info.X_WC.translation() = p_WC;
  std::string why;
  if (plannedMoveTo(b, robot, r.q, info, why)) return true;
  b.failure_point = info.global_point;
  b.failure_pass = info.pass;
  b.out.failure =
      "path " + std::to_string(info.path) + " point 0: no collision-free move to it: " + why;
  return false;
}

// A path's first point without a link planner, reached from the arm's last knot (or the seed);
// R_WC as the arm leaves it. On failure false, with knots perhaps appended (the caller undoes).
bool joinedStart(Builder& b, const RobotModel& robot, const Vec3& p_WC, Mat3& R_WC,
                 const Eigen::VectorXd& seed, const std::optional<ArmConfig>& branch,
                 TrajectoryKnot info) {
  const TrajectoryOptions& options = b.options;
  // A path's first point: solved nearest the arm's last pose (or the seed), reached by a
  // joint-space move timed by the joints' speed limits, held still at the very start. Between
  // paths the tool first rises straight up by link_lift_m above the higher of the two points,
  // moves there in joint space, and comes straight down: a joint-space move between two points
  // on the die, with the wrist turned differently, may sweep the tool through it.
  const bool start = b.out.knots.empty();
  const bool lift = !start && options.link_lift_m > 0.0;
  Vec3 p_join = p_WC;
  if (lift) {
    const Vec3 p_last = b.out.knots.back().X_WC.translation();
    const double z = std::max(p_last.z(), p_WC.z()) + options.link_lift_m;
    p_join.z() = z;
    if (!b.moveTo(Vec3(p_last.x(), p_last.y(), z), b.out.knots.back().X_WC.linear(),
                  options.link_feed_m_per_s, info)) {
      return false;
    }
  }
  const Eigen::VectorXd from = start ? seed : b.out.knots.back().q;
  IkOptions start_ik = options.ik;
  if (branch) start_ik.config = branch;
  const IkResult r = b.ik.solve(b.flangeInBase(p_join, R_WC), from, start_ik);
  if (!r.ok) {
    b.fail(info, r);
    return false;
  }
  info.q = r.q;
  info.X_WC.linear() = R_WC;
  info.X_WC.translation() = p_join;
  b.have_before = false;
  if (start) {
    b.out.knots.push_back(info);
    info.t_s = options.dwell_s;
  } else {
    info.t_s = b.out.knots.back().t_s + easedMoveTime(robot.chain, options, r.q - from);
    info.eased = true;
    b.out.knots.push_back(info);
    info.eased = false;
    info.t_s += options.settle_s;
  }
  b.out.knots.push_back(info);
  if (!lift) return true;
  const bool ok = b.moveTo(p_WC, R_WC, options.link_feed_m_per_s, info);
  if (ok && options.free_roll) R_WC = b.out.knots.back().X_WC.linear();
  return ok;
}

// Appends path `pi` to the trajectory, its roll about the tool axis starting from R_WC turned by
// `roll` about the first point's axis (then carried by parallel transport, or with free_roll left
// to the arm), its first point solved on `branch` when one is given. On failure the trajectory
// is left as it was and false returned (the failure in b.out.failure).
bool followPath(Builder& b, const RobotModel& robot, const ToolPath& path, int pi, int global,
                const Vec3& axis_C, const Tool& tool, const Eigen::VectorXd& seed, double roll,
                const std::optional<ArmConfig>& branch, Mat3& R_WC) {
  const TrajectoryOptions& options = b.options;
  const auto& points = path.points;
  const std::size_t knots_before = b.out.knots.size();
  const Mat3 R_before = R_WC;
  MoveKind previous_kind = MoveKind::kLink;
  bool ok = true;
  for (std::size_t i = 0; i < points.size() && ok; ++i) {
    const ToolPathPoint& pt = points[i];
    const Vec3 axis_W = pt.axis_P.normalized();
    const Vec3 p_WC = commandedTcp(tool, options, pt, axis_W);
    R_WC = alignAxis(R_WC, axis_C, axis_W);  // parallel transport of the roll
    if (i == 0) R_WC = Eigen::AngleAxisd(roll, axis_W).toRotationMatrix() * R_WC;
    TrajectoryKnot info;
    info.path = pi;
    info.point = static_cast<int>(i);
    info.global_point = global + static_cast<int>(i);
    info.pass = pt.pass;
    info.kind = i == 0 ? MoveKind::kLink : segmentKind(previous_kind, pt.kind);
    previous_kind = pt.kind;
    if (i > 0) {
      const double feed = pt.feed_m_per_s > 0.0 ? pt.feed_m_per_s : options.default_feed_m_per_s;
      ok = b.moveTo(p_WC, R_WC, feed, info);
      if (ok && options.free_roll) R_WC = b.out.knots.back().X_WC.linear();
      continue;
    }
    if (options.air_moves) {
      const bool hinted = std::size_t(pi) < options.start_hints.size() &&
                          options.start_hints[pi].size() == robot.chain.dof();
      ok = plannedLink(b, robot, p_WC, R_WC, branch, hinted ? &options.start_hints[pi] : nullptr,
                       info);
      continue;
    }
    ok = joinedStart(b, robot, p_WC, R_WC, seed, branch, info);
  }
  if (!ok) {
    b.out.knots.resize(knots_before);
    R_WC = R_before;
    b.have_before = false;
  }
  return ok;
}

// The rolls a path may start with: the carried one first, then turns of growing size either
// way, so a path the arm follows as carried keeps its roll.
std::vector<double> startRolls(int roll_candidates) {
  std::vector<double> rolls = {0.0};
  const int turns = std::max(1, roll_candidates);
  for (int k = 1; 2 * k <= turns; ++k) {
    const double a = 2.0 * M_PI * k / turns;
    rolls.push_back(a);
    if (2 * k < turns) rolls.push_back(-a);
  }
  return rolls;
}

// The arm at home (the seed), held for dwell_s: where a trajectory with air moves starts.
void startAtHome(Builder& b, const RobotModel& robot, const Workcell& cell,
                 const Eigen::VectorXd& seed) {
  TrajectoryKnot home;
  home.q = seed;
  home.X_WC = cell.robot.X_WB * forwardKinematics(robot.chain, seed) * b.X_FC;
  b.out.knots.push_back(home);
  home.t_s = b.options.dwell_s;
  b.out.knots.push_back(home);
}

// What every path of a trajectory is followed with.
struct PathStarts {
  const RobotModel& robot;
  const Tool& tool;
  const Vec3& axis_C;
  const Eigen::VectorXd& seed;
  const std::vector<double>& rolls;  // the rolls each start is tried at
};

// Appends path `pi` from the first start the arm can follow it from, or records it skipped.
void appendPath(Builder& b, const PathStarts& s, const ToolPath& path, std::size_t pi, int global,
                Mat3& R_WC) {
  const TrajectoryOptions& options = b.options;
  const std::vector<double>& rolls = s.rolls;
  // A path the arm cannot follow from any start is left out whole; the arm goes on to the
  // next. Starts: the branch nearest the arm's pose, then the others (a wrist nearer the middle
  // of its joint ranges may follow what the nearest cannot), each at every roll.
  std::vector<std::optional<ArmConfig>> branches = {std::nullopt};
  // An arm without named branches (no virtual robot) has one start per roll.
  if (options.try_branches && b.ik.configOf(s.seed)) {
    for (const std::string& name : allArmConfigNames()) branches.push_back(parseArmConfig(name));
  }
  std::string first_failure;
  int first_point = -1, first_pass = 0;
  bool ok = false;
  const bool hinted = pi < options.start_hints.size() && options.start_hints[pi].size() > 0;
  const std::size_t starts = hinted ? 1 : branches.size() * rolls.size();
  for (std::size_t k = 0; k < starts && !ok; ++k) {
    ok = followPath(b, s.robot, path, static_cast<int>(pi), global, s.axis_C, s.tool, s.seed,
                    rolls[k % rolls.size()], branches[k / rolls.size()], R_WC);
    if (ok) break;
    if (first_failure.empty()) {
      first_failure = b.out.failure;
      first_point = b.failure_point;
      first_pass = b.failure_pass;
    }
    b.out.failure.clear();
  }
  if (!ok) {
    b.out.skipped.push_back({static_cast<int>(pi), first_point, first_pass,
                             first_failure + " (from every one of " + std::to_string(starts) +
                                 " starts: branches and rolls about the tool axis)"});
  }
}

// The planned move back home; where there is none, the end says why.
void returnHome(Builder& b, const RobotModel& robot, const Workcell& cell,
                const Eigen::VectorXd& seed) {
  TrajectoryKnot info = b.out.knots.back();
  info.kind = MoveKind::kLink;
  info.X_WC = cell.robot.X_WB * forwardKinematics(robot.chain, seed) * b.X_FC;
  std::string why;
  if (!plannedMoveTo(b, robot, seed, info, why)) b.out.end_note = why;
}

}  // namespace

// Stretches knot durations until no joint's speed changes between consecutive linear moves by
// more than its acceleration limit allows over them (the joint's speed limit reached in
// accel_time_s): a forward pass slows the moves that speed up, a backward pass those before a
// slow-down. Eased moves and holds start and end at rest, so they count as speed 0. Then the
// cubic sampleTrajectory follows between the knots is held to the same limits (see below).
void limitAcceleration(const KinematicChain& chain, const TrajectoryOptions& options,
                       std::vector<TrajectoryKnot>& knots) {
  if (!(options.accel_time_s > 0.0) || knots.size() < 3) return;
  const int n = chain.dof();
  Eigen::VectorXd accel(n);
  for (int j = 0; j < n; ++j) {
    const double v = chain.joints[j].limits.velocity * options.joint_speed_fraction;
    accel[j] = v > 0.0 ? v / options.accel_time_s : std::numeric_limits<double>::infinity();
  }
  const std::size_t m = knots.size();
  std::vector<double> T(m, 0.0);  // T[i]: the move from knot i - 1 to knot i
  for (std::size_t i = 1; i < m; ++i) T[i] = knots[i].t_s - knots[i - 1].t_s;
  auto speed = [&](std::size_t i, int j) {
    if (knots[i].eased || !(T[i] > 0.0)) return 0.0;
    return (knots[i].q[j] - knots[i - 1].q[j]) / T[i];
  };
  // Stretches move i until its speed differs from move `other`'s by at most what accel allows.
  auto fit = [&](std::size_t i, std::size_t other) {
    if (knots[i].eased || knots[other].eased) return;
    for (int guard = 0; guard < 200; ++guard) {
      bool ok = true;
      for (int j = 0; j < n && ok; ++j) {
        ok = std::abs(speed(i, j) - speed(other, j)) <= accel[j] * 0.5 * (T[i] + T[other]);
      }
      if (ok) return;
      T[i] *= 1.1;
    }
  };
  for (std::size_t i = 2; i < m; ++i) {
    // Forward: a move faster than the one before is slowed to what it can reach.
    bool faster = false;
    for (int j = 0; j < n; ++j)
      faster = faster || std::abs(speed(i, j)) > std::abs(speed(i - 1, j));
    if (faster) fit(i, i - 1);
  }
  for (std::size_t i = m - 2; i >= 1; --i) {
    bool faster = false;
    for (int j = 0; j < n; ++j)
      faster = faster || std::abs(speed(i, j)) > std::abs(speed(i + 1, j));
    if (faster) fit(i, i + 1);
  }
  // Then the cubic itself (sampleTrajectory: PCHIP, at rest where a pass starts or ends or an
  // eased move begins or ends): its acceleration at either end of move i, (6 d - 4 m0 - 2 m1) / T
  // and (2 m0 + 4 m1 - 6 d) / T for the move's mean speed d and the knots' velocities m0, m1,
  // within each joint's limit, the move stretched until it is; sweeps until none stretches (a
  // slower move changes its neighbours' knot velocities).
  auto at = [&](std::size_t i, int j) {  // knotVelocity's, from the T being fitted
    if (i == 0 || i + 1 >= m || knots[i].eased || knots[i + 1].eased) return 0.0;
    if (knots[i].kind != knots[i + 1].kind) return 0.0;
    const double d0 = speed(i, j), d1 = speed(i + 1, j);
    if (!(d0 * d1 > 0.0)) return 0.0;
    const double w0 = 2.0 * T[i + 1] + T[i], w1 = T[i + 1] + 2.0 * T[i];
    return (w0 + w1) / (w0 / d0 + w1 / d1);
  };
  auto cubicOk = [&](std::size_t i) {
    for (int j = 0; j < n; ++j) {
      const double d = speed(i, j), m0 = at(i - 1, j), m1 = at(i, j);
      const double a0 = (6.0 * d - 4.0 * m0 - 2.0 * m1) / T[i];
      const double a1 = (2.0 * m0 + 4.0 * m1 - 6.0 * d) / T[i];
      if (std::max(std::abs(a0), std::abs(a1)) > accel[j]) return false;
    }
    return true;
  };
  for (int sweep = 0; sweep < 100; ++sweep) {
    bool stretched = false;
    for (std::size_t i = 1; i < m; ++i) {
      if (knots[i].eased || !(T[i] > 0.0)) continue;
      for (int guard = 0; guard < 200 && !cubicOk(i); ++guard) {
        T[i] *= 1.05;
        stretched = true;
      }
    }
    if (!stretched) break;
  }
  for (std::size_t i = 1; i < m; ++i) knots[i].t_s = knots[i - 1].t_s + T[i];
}

Trajectory buildTrajectory(const RobotModel& robot, const Workcell& cell,
                           const std::vector<ToolPath>& paths_W, const Eigen::VectorXd& seed,
                           const TrajectoryOptions& options) {
  Builder b(robot, cell, options);
  const Tool& tool = cell.tool;
  const Vec3 axis_C = tool.complianceAxis_C();
  Mat3 R_WC =
      (cell.robot.X_WB * forwardKinematics(robot.chain, seed) * tool.X_FT * tool.X_TC).linear();
  const std::vector<double> rolls = startRolls(options.roll_candidates);
  if (options.air_moves) startAtHome(b, robot, cell, seed);  // start at home
  const PathStarts starts{robot, tool, axis_C, seed, rolls};
  int global = 0;
  for (std::size_t pi = 0; pi < paths_W.size(); ++pi) {
    appendPath(b, starts, paths_W[pi], pi, global, R_WC);
    global += static_cast<int>(paths_W[pi].points.size());
  }
  const std::size_t home_knots = options.air_moves ? 2 : 0;
  if (b.out.knots.size() > home_knots && options.air_moves) {  // and back home
    returnHome(b, robot, cell, seed);
  }
  if (b.out.knots.size() <= home_knots) {
    b.out.knots.clear();
    b.out.failure = paths_W.empty()
                        ? "no tool path points"
                        : "the robot can follow none of the " + std::to_string(paths_W.size()) +
                              " tool paths" +
                              (b.out.skipped.empty() ? std::string()
                                                     : " (first: " + b.out.skipped[0].reason + ")");
    return b.out;
  }
  limitAcceleration(robot.chain, options, b.out.knots);
  TrajectoryKnot end = b.out.knots.back();
  end.t_s += options.dwell_s;
  b.out.knots.push_back(end);
  b.out.ok = true;
  return b.out;
}

namespace {

// The velocity at knot j of the monotone cubic (PCHIP, Fritsch-Butland weights) through the
// knots, joint by joint: zero at the ends, at a knot where a joint turns or holds, where a move
// eased from rest to rest begins or ends, and where the kind of move changes (a pass starts and
// ends at rest: the approach lands, the retract lifts off, neither blends into the pass); else the
// weighted harmonic mean of the slopes on either side, so that no joint overshoots the knots it
// moves between.
void knotVelocity(const std::vector<TrajectoryKnot>& k, std::size_t j, Eigen::VectorXd& m) {
  m.setZero(k[j].q.size());
  if (j == 0 || j + 1 >= k.size() || k[j].eased || k[j + 1].eased) return;
  if (k[j].kind != k[j + 1].kind) return;
  const double h0 = k[j].t_s - k[j - 1].t_s, h1 = k[j + 1].t_s - k[j].t_s;
  if (!(h0 > 0.0) || !(h1 > 0.0)) return;
  const double w0 = 2.0 * h1 + h0, w1 = h1 + 2.0 * h0;
  for (Eigen::Index a = 0; a < m.size(); ++a) {
    const double d0 = (k[j].q[a] - k[j - 1].q[a]) / h0;
    const double d1 = (k[j + 1].q[a] - k[j].q[a]) / h1;
    if (d0 * d1 > 0.0) m[a] = (w0 + w1) / (w0 / d0 + w1 / d1);
  }
}

}  // namespace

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
  // Cubic Hermite on [i-1, i] with the knots' velocities: an eased move (both zero) is
  // 3s^2 - 2s^3 of its displacement.
  thread_local Eigen::VectorXd m0, m1;
  knotVelocity(k, i - 1, m0);
  knotVelocity(k, i, m1);
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
               h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s,
               d11 = 3 * s2 - 2 * s;
  q = h00 * k[i - 1].q + (h10 * span) * m0 + h01 * k[i].q + (h11 * span) * m1;
  qd = (d00 * k[i - 1].q + (d10 * span) * m0 + d01 * k[i].q + (d11 * span) * m1) / span;
  return i;
}

}  // namespace props
