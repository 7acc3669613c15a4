// Protocol (TRAC-IK's): joint vectors uniform within the limits -> FK -> IK seeded at the middle
// of the ranges; a pose counts as solved only after an independent FK check, and a failure is
// charged a 5 ms timeout. Paths: 100 straight joint-space segments of 200 steps of at most
// 0.0025 rad per joint, each pose seeded by the previous solution.

#include "bench/ik_bench.h"

#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

#include "twin/core/error.h"
#include "twin/core/ik.h"
#ifdef PROPS_HAVE_KDL
#include "twin/reference/kdl_reference.h"
#endif

namespace props::bench {
namespace {

constexpr double kTimeoutUs = 5000.0;
constexpr double kPi = 3.14159265358979323846;

double now_us() {
  return std::chrono::duration<double, std::micro>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

Eigen::VectorXd randomWithin(const KinematicChain& chain, std::mt19937_64& rng, double margin) {
  return randomConfiguration(chain, rng, margin);
}

bool checked(const KinematicChain& chain, const Iso3& X, const Eigen::VectorXd& q, double tol,
             double& pos, double& rot) {
  const Iso3 Y = forwardKinematics(chain, q);  // the independent check: FK of the answer
  pos = (Y.translation() - X.translation()).norm();
  rot = rotationDistance(Y.linear(), X.linear());
  return pos <= tol && rot <= tol && withinLimits(chain, q);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i =
      std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5));
  return v[i];
}

// Random reachable poses, solved from the middle of the ranges.
void randomPoses(const KinematicChain& chain, IkSolver& solver, const IkOptions& options,
                 const Eigen::VectorXd& mid, const std::vector<Iso3>& poses, IkBenchResult& r) {
  std::vector<double> times;
  int solved = 0;
  double iters = 0.0, max_pos = 0.0, max_rot = 0.0;
  for (const Iso3& X : poses) {
    const double t0 = now_us();
    const IkResult ik = solver.solve(X, mid, options);
    const double t = now_us() - t0;
    double pos, rot;
    const bool ok = ik.ok && checked(chain, X, ik.q, options.tolerance, pos, rot);
    times.push_back(ok ? t : kTimeoutUs);
    iters += ik.iterations;
    if (ok) {
      ++solved;
      max_pos = std::max(max_pos, pos);
      max_rot = std::max(max_rot, rot);
    }
  }
  double mean = 0.0;
  for (double t : times) mean += t;
  mean /= static_cast<double>(times.size());
  r.solve_rate = static_cast<double>(solved) / r.samples;
  r.mean_us = mean;
  r.p50_us = percentile(times, 0.5);
  r.p99_us = percentile(times, 0.99);
  r.mean_iters = iters / r.samples;
  r.max_pos_err_m = max_pos;
  r.max_rot_err_rad = max_rot;
}

// Straight joint-space segments, each pose seeded by the previous solution.
void paths(const KinematicChain& chain, IkSolver& solver, const IkOptions& options,
           std::mt19937_64& rng, IkBenchResult& r) {
  const int segments = 100, steps = 200;
  const double step_max = 0.0025;
  int path_failures = 0, path_jumps = 0;
  double max_ratio = 0.0, path_time = 0.0;
  for (int s = 0; s < segments; ++s) {
    const Eigen::VectorXd q_a = randomWithin(chain, rng, steps * step_max);
    Eigen::VectorXd delta(chain.dof());
    for (int k = 0; k < chain.dof(); ++k)
      delta[k] = std::uniform_real_distribution<double>(-step_max, step_max)(rng);
    const double true_step = delta.cwiseAbs().maxCoeff();
    Eigen::VectorXd previous = q_a, before;
    for (int i = 1; i <= steps; ++i) {
      const Iso3 X = forwardKinematics(chain, q_a + i * delta);
      const double t0 = now_us();
      const IkResult ik = solver.solveStep(X, previous, options, i > 1 ? &before : nullptr);
      path_time += now_us() - t0;
      double pos, rot;
      if (!(ik.ok && checked(chain, X, ik.q, options.tolerance, pos, rot))) {
        ++path_failures;
        continue;
      }
      const double step = (ik.q - previous).cwiseAbs().maxCoeff();
      if (step > 0.1) ++path_jumps;
      max_ratio = std::max(max_ratio, step / true_step);
      before = previous;
      previous = ik.q;
    }
  }
  r.path_steps = segments * steps;
  r.path_failures = path_failures;
  r.path_jumps = path_jumps;
  r.path_max_step_ratio = max_ratio;
  r.path_us_per_step = path_time / (segments * steps);
}

#ifdef PROPS_HAVE_KDL
// KDL's LMA with random restarts on the same poses, within the same timeout.
void kdlReference(const IkBenchOptions& args, const KinematicChain& chain,
                  const Eigen::VectorXd& mid, const std::vector<Iso3>& poses, IkBenchResult& r) {
  KdlLmaReference kdl(args.urdf, chain);
  int kdl_solved = 0;
  double kdl_time = 0.0;
  std::uint64_t restart_seed = args.rng_seed;
  for (const Iso3& X : poses) {
    Eigen::VectorXd q;
    const double t0 = now_us();
    const bool ok = kdl.solve(X, mid, args.tol, kTimeoutUs, ++restart_seed, q);
    const double t = now_us() - t0;
    double pos, rot;
    const bool good = ok && checked(chain, X, q, args.tol, pos, rot);
    kdl_solved += good;
    kdl_time += good ? t : std::max(t, kTimeoutUs);
  }
  r.kdl_lma_solve_rate = static_cast<double>(kdl_solved) / args.samples;
  r.kdl_lma_mean_us = kdl_time / args.samples;
  r.speedup_vs_kdl = (kdl_time / args.samples) / r.mean_us;
}
#endif

}  // namespace

IkBenchResult runIkBench(const IkBenchOptions& args) {
  if (args.samples <= 0) throw InputError("--samples: expected a positive count");
  const RobotModel robot = loadUrdfRobot(args.urdf, args.robot);
  const KinematicChain& chain = robot.chain;
  IkSolver solver(chain);
  IkOptions options;
  options.tolerance = args.tol;
  const Eigen::VectorXd mid = midRange(chain);  // TRAC-IK's neutral seed

  IkBenchResult r;
  r.robot = robot.name;
  r.dof = chain.dof();
  r.near_position = solver.hasNearPosition();
  if (const VirtualRobot* v = solver.virtualRobot()) {
    r.wrist_shifts_m = std::make_pair(v->shift5(), v->shift6());
  }
  r.tol = args.tol;
  r.samples = args.samples;
  std::mt19937_64 rng(args.rng_seed);
  std::vector<Iso3> poses;
  for (int i = 0; i < args.samples; ++i)
    poses.push_back(forwardKinematics(chain, randomWithin(chain, rng, 0.0)));
  randomPoses(chain, solver, options, mid, poses, r);
  paths(chain, solver, options, rng, r);
#ifdef PROPS_HAVE_KDL
  if (args.kdl) kdlReference(args, chain, mid, poses, r);
#endif
  return r;
}

}  // namespace props::bench
