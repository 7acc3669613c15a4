#include "twin/core/kinematics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace props {
namespace {

void requireSize(const KinematicChain& chain, const Eigen::VectorXd& q) {
  if (q.size() != chain.dof()) {
    throw std::invalid_argument("expected " + std::to_string(chain.dof()) + " joint values, got " +
                                std::to_string(q.size()));
  }
}

}  // namespace

const char* toString(JointType type) {
  return type == JointType::kRevolute ? "revolute" : "prismatic";
}

Iso3 jointScrew(const ZrpJoint& joint, double q) {
  Iso3 X = Iso3::Identity();
  if (joint.type == JointType::kPrismatic) {
    X.translation() = q * joint.u_B;
    return X;
  }
  // Rotation about the line through b with direction u: x -> R (x - b) + b.
  const Mat3 R = rotationAbout(joint.u_B, q);
  X.linear() = R;
  X.translation() = joint.b_B - R * joint.b_B;
  return X;
}

Iso3 screwProduct(const KinematicChain& chain, const Eigen::VectorXd& q, int k) {
  requireSize(chain, q);
  Iso3 X = Iso3::Identity();
  for (int j = 0; j < k; ++j) X = X * jointScrew(chain.joints[j], q[j]);
  return X;
}

Iso3 forwardKinematics(const KinematicChain& chain, const Eigen::VectorXd& q) {
  return screwProduct(chain, q, chain.dof()) * chain.X_BT0;
}

void jacobian(const KinematicChain& chain, const Eigen::VectorXd& q,
              Eigen::Matrix<double, 6, Eigen::Dynamic>& J) {
  Iso3 X_BT;
  forwardKinematicsAndJacobian(chain, q, X_BT, J);
}

void forwardKinematicsAndJacobian(const KinematicChain& chain, const Eigen::VectorXd& q, Iso3& X_BT,
                                  Eigen::Matrix<double, 6, Eigen::Dynamic>& J) {
  requireSize(chain, q);
  J.resize(6, chain.dof());
  // First pass: each joint's moved axis (u, b) into J's columns; the tip is known only at the end,
  // so the linear parts u x (p_tip - b) = u x p_tip - u x b are finished in a second, cheap pass.
  Iso3 X = Iso3::Identity();  // product of the screws before joint k
  for (int k = 0; k < chain.dof(); ++k) {
    const ZrpJoint& joint = chain.joints[k];
    const Vec3 u = X.linear() * joint.u_B;
    if (joint.type == JointType::kPrismatic) {
      J.col(k) << u, Vec3::Zero();
    } else {
      J.col(k) << -u.cross(X * joint.b_B), u;
    }
    X = X * jointScrew(joint, q[k]);
  }
  X_BT = X * chain.X_BT0;
  const Vec3 p = X_BT.translation();
  for (int k = 0; k < chain.dof(); ++k) {
    if (chain.joints[k].type == JointType::kRevolute) {
      J.col(k).head<3>() += J.col(k).tail<3>().cross(p);
    }
  }
}

Eigen::VectorXd midRange(const KinematicChain& chain) {
  Eigen::VectorXd q(chain.dof());
  for (int k = 0; k < chain.dof(); ++k) {
    const JointLimits& lim = chain.joints[k].limits;
    q[k] = lim.bounded ? 0.5 * (lim.lower + lim.upper) : 0.0;
  }
  return q;
}

Eigen::VectorXd armHome(const KinematicChain& chain, const std::vector<double>& home) {
  if (home.empty()) return midRange(chain);
  if (home.size() != static_cast<std::size_t>(chain.dof())) {
    throw std::invalid_argument("armHome: expected " + std::to_string(chain.dof()) +
                                " joint values, got " + std::to_string(home.size()));
  }
  return Eigen::Map<const Eigen::VectorXd>(home.data(), static_cast<Eigen::Index>(home.size()));
}

bool withinLimits(const KinematicChain& chain, const Eigen::VectorXd& q) {
  requireSize(chain, q);
  for (int k = 0; k < chain.dof(); ++k) {
    const JointLimits& lim = chain.joints[k].limits;
    if (lim.bounded && (q[k] < lim.lower || q[k] > lim.upper)) return false;
  }
  return true;
}

Eigen::VectorXd randomConfiguration(const KinematicChain& chain, std::mt19937_64& rng,
                                    double margin) {
  Eigen::VectorXd q(chain.dof());
  for (int k = 0; k < chain.dof(); ++k) {
    const JointLimits& l = chain.joints[k].limits;
    const bool bounded = l.bounded && std::isfinite(l.lower) && std::isfinite(l.upper);
    const double lo = (bounded ? l.lower : -M_PI) + margin;
    const double hi = (bounded ? l.upper : M_PI) - margin;
    q[k] = std::uniform_real_distribution<double>(lo, std::max(lo, hi))(rng);
  }
  return q;
}

}  // namespace props
