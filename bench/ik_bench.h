#pragma once
// The workload of `props ik-bench`: solve rate and speed of the IK on random reachable poses and
// along joint-space paths, beside KDL's LMA with random restarts on the same poses in the same
// run (where PROPS is built with KDL).

#include <cstdint>
#include <optional>
#include <string>

#include "twin/urdf/urdf_loader.h"

namespace props::bench {

struct IkBenchOptions {
  std::string urdf;
  UrdfOptions robot;
  int samples = 10000;
  std::uint64_t rng_seed = 1;
  double tol = 1e-5;
  bool kdl = true;  // false: skip the KDL reference
};

struct IkBenchResult {
  std::string robot;
  int dof = 0;
  bool near_position = false;
  std::optional<std::pair<double, double>> wrist_shifts_m;  // the virtual robot's, if any
  double tol = 0.0;
  int samples = 0;
  // Random poses: a failure is charged the 5 ms timeout in the times.
  double solve_rate = 0.0, mean_us = 0.0, p50_us = 0.0, p99_us = 0.0, mean_iters = 0.0;
  double max_pos_err_m = 0.0, max_rot_err_rad = 0.0;  // of the solved poses
  // Paths, each pose seeded by the previous solution.
  int path_steps = 0, path_failures = 0, path_jumps = 0;
  double path_max_step_ratio = 0.0, path_us_per_step = 0.0;
  // KDL's LMA with restarts on the same poses; empty when not run.
  std::optional<double> kdl_lma_solve_rate, kdl_lma_mean_us, speedup_vs_kdl;
};

// Throws InputError for a count that is not positive and for a robot that does not load.
IkBenchResult runIkBench(const IkBenchOptions& options);

}  // namespace props::bench
