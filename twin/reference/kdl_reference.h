#pragma once
// KDL's ChainIkSolverPos_LMA with random restarts: the reference `props ik-bench` compares with.

#include <cstdint>
#include <memory>
#include <string>

#include "twin/core/kinematics.h"

namespace props {

class KdlLmaReference {
 public:
  // Loads the chain base -> tip of the URDF with kdl_parser; throws std::runtime_error.
  KdlLmaReference(const std::string& urdf_file, const KinematicChain& chain);
  ~KdlLmaReference();

  // Solves from `seed`, restarting from random configurations within the limits until a result
  // is within `tolerance` (checked with PROPS's FK) or `budget_us` has passed. True when solved;
  // q is then wrapped into the joint limits.
  bool solve(const Iso3& X_BT, const Eigen::VectorXd& seed, double tolerance, double budget_us,
             std::uint64_t rng_seed, Eigen::VectorXd& q);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace props
