#include "twin/physics/simulate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "twin/core/contact_surface.h"

namespace props {

double fastestFeed(const std::vector<ToolPath>& paths, double default_feed_m_per_s) {
  double fastest = default_feed_m_per_s;
  for (const ToolPath& path : paths) {
    for (const ToolPathPoint& p : path.points) fastest = std::max(fastest, p.feed_m_per_s);
  }
  return fastest;
}

RunRecord simulateRun(const RobotModel& robot, const Workcell& cell, const TriangleMesh& die_W,
                      const std::vector<ToolPath>& paths_W, const SimulationOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  const double press = options.press_depth_m >= 0.0
                           ? options.press_depth_m
                           : cell.tool.compliance.pressDepthFor(options.band.target_n);
  TrajectoryOptions topt = options.trajectory;
  topt.press_depth_m = press;
  const Eigen::VectorXd seed =
      options.seed.size() == robot.chain.dof() ? options.seed : midRange(robot.chain);
  const Trajectory traj = buildTrajectory(robot, cell, paths_W, seed, topt);
  RunRecord rec = simulateTrajectory(robot, cell, die_W, traj, press,
                                     fastestFeed(paths_W, topt.default_feed_m_per_s), options);
  // The trajectory's time counts here as it did when it was built inside the run.
  rec.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  rec.real_time_factor = rec.wall_time_s > 0.0 ? rec.sim_time_s / rec.wall_time_s : 0.0;
  return rec;
}

namespace {

// The worst TCP error over the substeps, and when.
struct WorstTcp {
  double error_m = 0.0;
  double t_s = 0.0;
};

// The physics options of the run: the contact breaking threshold raised to the fastest feed.
PhysicsOptions physicsFor(const SimulationOptions& options, double fastest) {
  PhysicsOptions physics = options.physics;
  if (physics.substep_hz > 0.0) {
    physics.contact_distance_m = std::max(
        physics.contact_distance_m, options.contact_travel_substeps * fastest / physics.substep_hz);
  }
  return physics;
}

// Follows the trajectory substep by substep, each recorded in rec (with the joints' worst
// tracking); returns the worst TCP error.
WorstTcp followTrajectory(PhysicsCell& world, const RobotModel& robot, const Workcell& cell,
                          const Trajectory& traj, const Iso3& X_FC, double dt, std::size_t steps,
                          const SimulationOptions& options, RunRecord& rec) {
  const Compliance& c = cell.tool.compliance;
  const Iso3& X_WB = cell.robot.X_WB;
  // The substeps: command the end of each substep, then record what the world did.
  const int n = robot.chain.dof();
  Eigen::VectorXd q(n), qd(n), q_target(n), qdd(n), qd_before = Eigen::VectorXd::Zero(n);
  PhysicsState state;
  std::size_t hint = 1;
  rec.joint_tracking_max_rad.assign(static_cast<std::size_t>(n), 0.0);
  rec.joint_tracking_max_t_s.assign(static_cast<std::size_t>(n), 0.0);
  double worst_tcp = 0.0, worst_tcp_t = 0.0;
  const std::size_t report_every = std::max<std::size_t>(1, steps / 200);
  for (std::size_t s = 1; s <= steps; ++s) {
    if (options.progress && s % report_every == 0) options.progress(double(s) / double(steps));
    const double t = static_cast<double>(s) * dt;
    hint = sampleTrajectory(traj, t, hint, q, qd);
    q_target = q - dt * qd;       // the motor reaches q_target + qd dt at the substep's end
    qdd = (qd - qd_before) / dt;  // the commanded acceleration over the substep
    qd_before = qd;
    world.step(q_target, qd, qdd);
    world.read(state);

    const std::size_t k = std::min(hint, traj.knots.size() - 1);
    const TrajectoryKnot& to = traj.knots[k];
    RunSample x;
    x.t_s = t;
    x.path = to.path;
    x.point = to.point;
    x.global_point = to.global_point;
    x.pass = to.pass;
    x.kind = to.kind;
    x.p_WC_cmd = (X_WB * forwardKinematics(robot.chain, q) * X_FC).translation();
    x.p_WC = (state.X_WF * X_FC).translation();
    x.joint_error_rad = (state.q - q).cwiseAbs().maxCoeff();
    for (int j = 0; j < n; ++j) {
      const double e = std::abs(state.q[j] - q[j]);
      if (e > rec.joint_tracking_max_rad[j]) {
        rec.joint_tracking_max_rad[j] = e;
        rec.joint_tracking_max_t_s[j] = t;
      }
    }
    x.compression_m = state.compression_m;
    x.force_n = state.f_W_die.dot(state.axis_W);
    x.lateral_force_n = (state.f_W_die - x.force_n * state.axis_W).norm();
    x.spring_force_n = c.stiffness_n_per_m * state.compression_m + c.preload_n;
    x.contacts = state.contacts;
    x.p_W_contact = state.p_W_contact;
    x.n_W_contact = state.n_W_contact;
    const double tcp_error = (x.p_WC - x.p_WC_cmd).norm();
    if (tcp_error > worst_tcp) {
      worst_tcp = tcp_error;
      worst_tcp_t = t;
    }
    rec.samples.push_back(x);
  }
  return WorstTcp{worst_tcp, worst_tcp_t};
}

// The run's failed segment when the arm strayed from its command beyond the bound.
FailedSegment trackingFailure(const RobotModel& robot, const RunRecord& rec, const WorstTcp& worst,
                              double dt, const SimulationOptions& options) {
  const int n = robot.chain.dof();
  const double worst_tcp = worst.error_m, worst_tcp_t = worst.t_s;
  // The joint that lagged most, and the sample where the TCP was farthest off.
  int joint = 0;
  for (int j = 1; j < n; ++j) {
    if (rec.joint_tracking_max_rad[j] > rec.joint_tracking_max_rad[joint]) joint = j;
  }
  const std::size_t at =
      std::min(rec.samples.size() - 1, static_cast<std::size_t>(std::lround(worst_tcp_t / dt)) - 1);
  const RunSample& x = rec.samples[at];
  char detail[300];
  std::snprintf(detail, sizeof detail,
                "the TCP was %.2f mm off its command at t %.3f s (bound %.2f mm); joint %s "
                "lagged most, %.4f rad at t %.3f s: the joint servos cannot carry this arm "
                "along the trajectory (too heavy for its effort limits or too fast)",
                1e3 * worst_tcp, worst_tcp_t, 1e3 * options.max_tcp_error_m,
                robot.chain.joints[joint].name.c_str(), rec.joint_tracking_max_rad[joint],
                rec.joint_tracking_max_t_s[joint]);
  FailedSegment f;
  f.path = x.path;
  f.pass = x.pass;
  f.first_point = f.last_point = x.global_point;
  f.t_begin_s = f.t_end_s = worst_tcp_t;
  f.samples = 1;
  f.reason = "tracking";
  f.detail = detail;
  return f;
}

// The failed segment of a path the arm cannot follow.
FailedSegment unreachableFailure(const SkippedPath& skip) {
  FailedSegment f;
  f.path = skip.path;
  f.pass = skip.pass;
  f.first_point = f.last_point = skip.global_point;
  f.samples = 0;
  f.reason = "unreachable";
  f.detail = skip.reason;
  return f;
}

}  // namespace

RunRecord simulateTrajectory(const RobotModel& robot, const Workcell& cell,
                             const TriangleMesh& die_W, const Trajectory& traj,
                             double press_depth_m, double fastest,
                             const SimulationOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  RunRecord rec;
  const Compliance& c = cell.tool.compliance;
  rec.press_depth_m = press_depth_m;
  rec.knots = static_cast<int>(traj.knots.size());
  if (!traj.ok) {
    rec.failure = traj.failure;
    return rec;
  }

  PhysicsCell world(robot, cell, die_W, physicsFor(options, fastest), options.exact_surface);
  const double dt = world.substep_s();
  rec.substep_s = dt;
  world.reset(traj.knots.front().q);
  const Iso3 X_FC = cell.tool.X_FC();
  const std::size_t steps = static_cast<std::size_t>(std::ceil(traj.duration_s() / dt));
  rec.samples.reserve(steps);

  const WorstTcp worst = followTrajectory(world, robot, cell, traj, X_FC, dt, steps, options, rec);
  rec.sim_time_s = static_cast<double>(steps) * dt;
  rec.contact_model = world.exactContact() ? "exact surface" : "mesh";
  rec.exact_contact_substeps = world.exactContactSubsteps();
  rec.mesh_contact_substeps = world.meshContactSubsteps();
  if (options.exact_surface) rec.edge_contact_queries = options.exact_surface->stats().on_edges;
  rec.validation = validateRun(rec.samples, options.band, c.stroke_m);
  if (worst.error_m > options.max_tcp_error_m) {
    const FailedSegment f = trackingFailure(robot, rec, worst, dt, options);
    rec.validation.failed.insert(rec.validation.failed.begin(), f);
    rec.validation.validated = false;
  }
  // A path the arm cannot follow is not validated either: the gate holds it back.
  for (const SkippedPath& skip : traj.skipped) {
    const FailedSegment f = unreachableFailure(skip);
    rec.validation.failed.push_back(f);
    rec.validation.validated = false;
  }
  rec.skipped_paths = static_cast<int>(traj.skipped.size());
  rec.ok = true;
  rec.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  rec.real_time_factor = rec.wall_time_s > 0.0 ? rec.sim_time_s / rec.wall_time_s : 0.0;
  return rec;
}

}  // namespace props
