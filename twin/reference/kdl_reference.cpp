#include "twin/reference/kdl_reference.h"

#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

#include <kdl/chain.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

namespace props {

struct KdlLmaReference::Impl {
  KinematicChain chain;
  KDL::Chain kdl_chain;
  std::unique_ptr<KDL::ChainIkSolverPos_LMA> lma;
};

KdlLmaReference::KdlLmaReference(const std::string& urdf_file, const KinematicChain& chain)
    : impl_(std::make_unique<Impl>()) {
  impl_->chain = chain;
  KDL::Tree tree;
  if (!kdl_parser::treeFromFile(urdf_file, tree)) {
    throw std::runtime_error(urdf_file + ": kdl_parser cannot read it");
  }
  if (!tree.getChain(chain.base_link, chain.tip_link, impl_->kdl_chain)) {
    throw std::runtime_error(urdf_file + ": KDL finds no chain " + chain.base_link + " -> " +
                             chain.tip_link);
  }
  Eigen::Matrix<double, 6, 1> weights = Eigen::Matrix<double, 6, 1>::Ones();  // equal weights
  impl_->lma =
      std::make_unique<KDL::ChainIkSolverPos_LMA>(impl_->kdl_chain, weights, 1e-7, 500, 1e-15);
}

KdlLmaReference::~KdlLmaReference() = default;

bool KdlLmaReference::solve(const Iso3& X_BT, const Eigen::VectorXd& seed, double tolerance,
                            double budget_us, std::uint64_t rng_seed, Eigen::VectorXd& q) {
  const auto start = std::chrono::steady_clock::now();
  const KinematicChain& chain = impl_->chain;
  const int n = chain.dof();
  KDL::Frame target;
  for (int i = 0; i < 3; ++i) {
    target.p(i) = X_BT.translation()[i];
    for (int j = 0; j < 3; ++j) target.M(i, j) = X_BT.linear()(i, j);
  }
  std::mt19937_64 rng(rng_seed);
  KDL::JntArray q_init(n), q_out(n);
  for (int k = 0; k < n; ++k) q_init(k) = seed[k];
  while (true) {
    impl_->lma->CartToJnt(q_init, target, q_out);
    q.resize(n);
    for (int k = 0; k < n; ++k) q[k] = q_out(k);
    // KDL ignores limits: a revolute result counts when some q + 2 pi m lies inside them.
    bool inside = true;
    for (int k = 0; k < n && inside; ++k) {
      const JointLimits& lim = chain.joints[k].limits;
      if (!lim.bounded) continue;
      if (chain.joints[k].type == JointType::kRevolute) {
        const double twopi = 2.0 * 3.14159265358979323846;
        q[k] -= std::floor((q[k] - lim.lower) / twopi) * twopi;
      }
      inside = q[k] >= lim.lower && q[k] <= lim.upper;
    }
    const Iso3 X = forwardKinematics(chain, q);
    if (inside && (X.translation() - X_BT.translation()).norm() <= tolerance &&
        rotationDistance(X.linear(), X_BT.linear()) <= tolerance) {
      return true;
    }
    const double elapsed =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    if (elapsed >= budget_us) return false;
    const Eigen::VectorXd restart = randomConfiguration(chain, rng);
    for (int k = 0; k < n; ++k) q_init(k) = restart[k];
  }
}

}  // namespace props
