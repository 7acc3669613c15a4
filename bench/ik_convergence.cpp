#include "bench/ik_convergence.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "twin/core/error.h"
#include "twin/core/ik.h"

namespace props::bench {
namespace {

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

}  // namespace

IkConvergenceResult runIkConvergence(const IkConvergenceOptions& args) {
  const RobotModel robot = loadUrdfRobot(args.urdf, args.robot);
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
    const Eigen::VectorXd q = randomConfiguration(chain, rng);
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
  IkConvergenceResult result;
  result.robot = robot.name;
  for (int c = 0; c < kCriteria; ++c) {
    IkConvergenceRow row;
    row.criterion = criterion(c);
    row.near_mean = near.mean(c);
    row.near_converged = static_cast<double>(near.converged[c]) / args.samples;
    row.plain_mean = plain.mean(c);
    row.plain_converged = static_cast<double>(plain.converged[c]) / args.samples;
    row.newton_mean = newton.mean(c);
    row.newton_converged = static_cast<double>(newton.converged[c]) / args.samples;
    result.rows.push_back(row);
  }
  return result;
}

}  // namespace props::bench
