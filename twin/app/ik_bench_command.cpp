// props ik-bench: solve rate and speed of the IK on random reachable poses and along joint-space
// paths, beside KDL's LMA with random restarts on the same poses in the same run.
//
// Protocol (TRAC-IK's): joint vectors uniform within the limits -> FK -> IK seeded at the middle
// of the ranges; a pose counts as solved only after an independent FK check, and a failure is
// charged a 5 ms timeout. Paths: 100 straight joint-space segments of 200 steps of at most
// 0.0025 rad per joint, each pose seeded by the previous solution.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <random>

#include <nlohmann/json.hpp>

#include "twin/app/commands.h"
#include "twin/pipeline/robot_options.h"
#include "twin/core/error.h"
#include "twin/core/ik.h"
#ifdef PROPS_HAVE_KDL
#include "twin/reference/kdl_reference.h"
#endif

namespace props {
namespace {

constexpr double kTimeoutUs = 5000.0;
constexpr double kPi = 3.14159265358979323846;

struct BenchArgs {
  std::string urdf;
  int samples = 10000;
  std::uint64_t rng_seed = 1;
  double tol = 1e-5;
  bool json = false;
  bool no_kdl = false;
  RobotFlags robot;
};

double now_us() {
  return std::chrono::duration<double, std::micro>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

Eigen::VectorXd randomWithin(const KinematicChain& chain, std::mt19937_64& rng, double margin) {
  Eigen::VectorXd q(chain.dof());
  for (int k = 0; k < chain.dof(); ++k) {
    const JointLimits& lim = chain.joints[k].limits;
    const double lo = (lim.bounded ? lim.lower : -kPi) + margin;
    const double hi = (lim.bounded ? lim.upper : kPi) - margin;
    q[k] = std::uniform_real_distribution<double>(lo, std::max(lo, hi))(rng);
  }
  return q;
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

void runBench(const BenchArgs& args) {
  if (args.samples <= 0) throw InputError("--samples: expected a positive count");
  const RobotModel robot = loadUrdfRobot(args.urdf, args.robot.options());
  const KinematicChain& chain = robot.chain;
  IkSolver solver(chain);
  IkOptions options;
  options.tolerance = args.tol;
  const Eigen::VectorXd mid = midRange(chain);  // TRAC-IK's neutral seed

  // Random reachable poses.
  std::mt19937_64 rng(args.rng_seed);
  std::vector<Iso3> poses;
  for (int i = 0; i < args.samples; ++i)
    poses.push_back(forwardKinematics(chain, randomWithin(chain, rng, 0.0)));
  std::vector<double> times;
  int solved = 0;
  double iters = 0.0, max_pos = 0.0, max_rot = 0.0;
  for (const Iso3& X : poses) {
    const double t0 = now_us();
    const IkResult r = solver.solve(X, mid, options);
    const double t = now_us() - t0;
    double pos, rot;
    const bool ok = r.ok && checked(chain, X, r.q, args.tol, pos, rot);
    times.push_back(ok ? t : kTimeoutUs);
    iters += r.iterations;
    if (ok) {
      ++solved;
      max_pos = std::max(max_pos, pos);
      max_rot = std::max(max_rot, rot);
    }
  }
  double mean = 0.0;
  for (double t : times) mean += t;
  mean /= static_cast<double>(times.size());

  // Paths.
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
      const IkResult r = solver.solveStep(X, previous, options, i > 1 ? &before : nullptr);
      path_time += now_us() - t0;
      double pos, rot;
      if (!(r.ok && checked(chain, X, r.q, args.tol, pos, rot))) {
        ++path_failures;
        continue;
      }
      const double step = (r.q - previous).cwiseAbs().maxCoeff();
      if (step > 0.1) ++path_jumps;
      max_ratio = std::max(max_ratio, step / true_step);
      before = previous;
      previous = r.q;
    }
  }

  nlohmann::json j;
  j["robot"] = robot.name;
  j["dof"] = chain.dof();
  j["near_position"] = solver.hasNearPosition();
  if (const VirtualRobot* v = solver.virtualRobot()) {
    j["wrist_shifts_m"] = {v->shift5(), v->shift6()};
  }
  j["tol"] = args.tol;
  j["samples"] = args.samples;
  j["solve_rate"] = static_cast<double>(solved) / args.samples;
  j["mean_us"] = mean;
  j["p50_us"] = percentile(times, 0.5);
  j["p99_us"] = percentile(times, 0.99);
  j["mean_iters"] = iters / args.samples;
  j["max_pos_err_m"] = max_pos;
  j["max_rot_err_rad"] = max_rot;
  j["path_steps"] = segments * steps;
  j["path_failures"] = path_failures;
  j["path_jumps"] = path_jumps;
  j["path_max_step_ratio"] = max_ratio;
  j["path_us_per_step"] = path_time / (segments * steps);

  j["kdl_lma_solve_rate"] = nullptr;
  j["kdl_lma_mean_us"] = nullptr;
#ifdef PROPS_HAVE_KDL
  if (!args.no_kdl) {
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
    j["kdl_lma_solve_rate"] = static_cast<double>(kdl_solved) / args.samples;
    j["kdl_lma_mean_us"] = kdl_time / args.samples;
    j["speedup_vs_kdl"] = (kdl_time / args.samples) / mean;
  }
#endif

  if (args.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s (%d joints, near position %s), tol %g, %d samples\n", robot.name.c_str(),
              chain.dof(), solver.hasNearPosition() ? "on" : "off", args.tol, args.samples);
  std::printf(
      "  random poses: solve rate %.5f, mean %.2f us, p50 %.2f us, p99 %.2f us, %.2f iterations\n",
      j["solve_rate"].get<double>(), mean, j["p50_us"].get<double>(), j["p99_us"].get<double>(),
      j["mean_iters"].get<double>());
  std::printf("  worst error of solved poses: %.3g m, %.3g rad\n", max_pos, max_rot);
  std::printf("  paths: %d steps, %d failures, %d jumps, max step ratio %.3f, %.2f us per step\n",
              segments * steps, path_failures, path_jumps, max_ratio,
              path_time / (segments * steps));
  if (!j["kdl_lma_solve_rate"].is_null()) {
    std::printf("  KDL LMA with restarts: solve rate %.5f, mean %.1f us (%.1fx slower)\n",
                j["kdl_lma_solve_rate"].get<double>(), j["kdl_lma_mean_us"].get<double>(),
                j["speedup_vs_kdl"].get<double>());
  }
}

}  // namespace

void addIkBenchCommand(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd =
      app.add_subcommand("ik-bench", "Benchmark the IK on random poses and paths, beside KDL");
  cmd->add_option("--urdf", args->urdf, "The robot's URDF")->required();
  cmd->add_option("--samples", args->samples, "Random poses")->capture_default_str();
  cmd->add_option("--rng-seed", args->rng_seed, "Seed of the pose generator")
      ->capture_default_str();
  cmd->add_option("--tol", args->tol, "Position (m) and rotation (rad) tolerance")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "Print one JSON object");
  cmd->add_flag("--no-kdl", args->no_kdl, "Skip the KDL reference");
  args->robot.addTo(*cmd);
  cmd->callback([args] { runBench(*args); });
}

}  // namespace props
