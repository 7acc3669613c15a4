// props ik-convergence --urdf FILE --out DIR: the paper's Fig. 8. Iterations of the
// deviation-function minimizing method to converge, against the convergence criterion (1e-2 to
// 1e-10), started from the near position (the virtual robot's branch of the pose's own
// configuration, with two position-deviation corrections) and from a fixed start without an
// initial-guess rule (the middle of the joint ranges, Kazerounian's method alone). The damped
// Newton refinement from the near position, which `props ik` uses, is shown beside them.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <random>

#include "twin/app/commands.h"
#include "twin/pipeline/csv.h"
#include "twin/pipeline/report.h"
#include "twin/pipeline/robot_options.h"
#include "twin/core/error.h"
#include "twin/core/ik.h"
#include "twin/png/chart.h"

namespace props {
namespace {

struct ConvergenceArgs {
  std::string urdf, out;
  int samples = 200;
  int max_sweeps = 3000;
  std::uint64_t rng_seed = 1;
  RobotFlags robot;
};

constexpr int kCriteria = 9;  // 1e-2 ... 1e-10

struct Tally {
  double sum[kCriteria] = {};
  int converged[kCriteria] = {};
  void add(const int* iterations, int cap) {
    for (int c = 0; c < kCriteria; ++c) {
      if (iterations[c] <= cap) {
        sum[c] += iterations[c];
        ++converged[c];
      }
    }
  }
  double mean(int c) const { return converged[c] ? sum[c] / converged[c] : std::nan(""); }
};

double criterion(int c) {
  return std::pow(10.0, -2 - c);
}

// Sweeps from q, recording the first sweep count at which each criterion is met.
void sweepsToCriteria(IkSolver& solver, const Iso3& X, Eigen::VectorXd q, int cap, int* out) {
  for (int c = 0; c < kCriteria; ++c) out[c] = cap + 1;
  for (int s = 0; s <= cap; ++s) {
    double pe, re;
    solver.poseError(X, q, pe, re);
    const double err = std::max(pe, re);
    bool all = true;
    for (int c = 0; c < kCriteria; ++c) {
      if (out[c] > cap && err <= criterion(c)) out[c] = s;
      all = all && out[c] <= cap;
    }
    if (all) return;
    solver.deviationSweeps(X, q, 0.0, 1);  // exactly one sweep
  }
}

void newtonToCriteria(IkSolver& solver, const Iso3& X, Eigen::VectorXd q, int* out) {
  int steps = 0;
  for (int c = 0; c < kCriteria; ++c) {
    solver.newtonRefine(X, q, criterion(c), 50 - steps, steps);
    double pe, re;
    solver.poseError(X, q, pe, re);
    out[c] = std::max(pe, re) <= criterion(c) ? steps : 51;
  }
}

void runConvergence(const ConvergenceArgs& args) {
  const RobotModel robot = loadUrdfRobot(args.urdf, args.robot.options());
  const KinematicChain& chain = robot.chain;
  IkSolver solver(chain);
  if (!solver.hasNearPosition()) {
    throw InputError(args.urdf + ": the near-position method needs 6 revolute joints");
  }
  if (args.samples <= 0) throw InputError("--samples: expected a positive count");
  const Eigen::VectorXd mid = midRange(chain);
  std::mt19937_64 rng(args.rng_seed);
  Tally near, plain, newton;
  int it[kCriteria];
  for (int i = 0; i < args.samples; ++i) {
    Eigen::VectorXd q(chain.dof());
    for (int k = 0; k < chain.dof(); ++k) {
      const JointLimits& lim = chain.joints[k].limits;
      q[k] = std::uniform_real_distribution<double>(lim.bounded ? lim.lower : -3.14159,
                                                    lim.bounded ? lim.upper : 3.14159)(rng);
    }
    const Iso3 X = forwardKinematics(chain, q);
    Eigen::VectorXd start;
    if (solver.nearPosition(X, q, solver.configOf(q), 2, start)) {
      sweepsToCriteria(solver, X, start, args.max_sweeps, it);
      near.add(it, args.max_sweeps);
      newtonToCriteria(solver, X, start, it);
      newton.add(it, 50);
    }
    sweepsToCriteria(solver, X, mid, args.max_sweeps, it);
    plain.add(it, args.max_sweeps);
  }

  std::string csv =
      "criterion,near_position_mean_iterations,near_position_converged,"
      "kazerounian_mean_iterations,kazerounian_converged,"
      "near_position_newton_mean_iterations,near_position_newton_converged\n";
  ChartSeries s_near{"NEAR POSITION + DEVIATION METHOD", {}, {}, {214, 39, 40}};
  ChartSeries s_plain{"DEVIATION METHOD (NO INITIAL GUESS RULE)", {}, {}, {31, 119, 180}};
  ChartSeries s_newton{"NEAR POSITION + NEWTON REFINEMENT", {}, {}, {44, 160, 44}};
  for (int c = 0; c < kCriteria; ++c) {
    const double v[7] = {criterion(c),
                         near.mean(c),
                         static_cast<double>(near.converged[c]) / args.samples,
                         plain.mean(c),
                         static_cast<double>(plain.converged[c]) / args.samples,
                         newton.mean(c),
                         static_cast<double>(newton.converged[c]) / args.samples};
    csv += csvRow(v, 7) + "\n";
    for (auto* s : {&s_near, &s_plain, &s_newton}) s->x.push_back(criterion(c));
    s_near.y.push_back(near.mean(c));
    s_plain.y.push_back(plain.mean(c));
    s_newton.y.push_back(newton.mean(c));
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(args.out, ec);
  if (ec) throw InputError(args.out + ": cannot create the folder: " + ec.message());
  const std::string csv_path = (fs::path(args.out) / "ik_convergence.csv").string();
  const std::string png_path = (fs::path(args.out) / "ik_convergence.png").string();
  ChartSpec spec;
  spec.title = "IK CONVERGENCE (" + robot.name + ", " + std::to_string(args.samples) + " POSES)";
  spec.x_label = "CONVERGENCE CRITERION (M AND RAD)";
  spec.y_label = "MEAN ITERATIONS";
  spec.log_x = true;
  spec.log_y = true;
  writePng(png_path, lineChart(spec, {s_near, s_plain, s_newton}));
  writeFileAtomically(csv_path, csv);
  std::cout << csv << "wrote " << csv_path << " and " << png_path << "\n";
}

}  // namespace

void addIkConvergenceCommand(CLI::App& app) {
  auto args = std::make_shared<ConvergenceArgs>();
  CLI::App* cmd = app.add_subcommand(
      "ik-convergence",
      "The paper's Fig. 8: iterations against the convergence criterion, CSV and PNG");
  cmd->add_option("--urdf", args->urdf, "The robot's URDF")->required();
  cmd->add_option("--out", args->out, "Folder for ik_convergence.csv and ik_convergence.png")
      ->required();
  cmd->add_option("--samples", args->samples, "Random reachable poses")->capture_default_str();
  cmd->add_option("--max-sweeps", args->max_sweeps, "Sweeps before a start counts as not converged")
      ->capture_default_str();
  cmd->add_option("--rng-seed", args->rng_seed, "Seed of the pose generator")
      ->capture_default_str();
  args->robot.addTo(*cmd);
  cmd->callback([args] { runConvergence(*args); });
}

}  // namespace props
