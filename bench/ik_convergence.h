#pragma once
// The workload of `props ik-convergence`, the paper's Fig. 8: iterations of the
// deviation-function minimizing method to converge, against the convergence criterion (1e-2 to
// 1e-10), started from the near position (the virtual robot's branch of the pose's own
// configuration, with two position-deviation corrections) and from a fixed start without an
// initial-guess rule (the middle of the joint ranges, Kazerounian's method alone). The damped
// Newton refinement from the near position, which `props ik` uses, is measured beside them.

#include <cstdint>
#include <string>
#include <vector>

#include "twin/urdf/urdf_loader.h"

namespace props::bench {

struct IkConvergenceOptions {
  std::string urdf;
  UrdfOptions robot;
  int samples = 200;
  int max_sweeps = 3000;
  std::uint64_t rng_seed = 1;
};

// One convergence criterion: the mean iterations of the starts that converged (NaN if none did)
// and the share of the poses that converged, for each method.
struct IkConvergenceRow {
  double criterion = 0.0;
  double near_mean = 0.0, near_converged = 0.0;
  double plain_mean = 0.0, plain_converged = 0.0;
  double newton_mean = 0.0, newton_converged = 0.0;
};

struct IkConvergenceResult {
  std::string robot;
  std::vector<IkConvergenceRow> rows;  // criteria 1e-2 ... 1e-10
};

// Throws InputError for a robot without the near-position method (6 revolute joints) and for a
// count that is not positive.
IkConvergenceResult runIkConvergence(const IkConvergenceOptions& options);

}  // namespace props::bench
