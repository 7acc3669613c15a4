#pragma once
// Serial-chain kinematics in the zero reference position form (Gupta 1986), as the paper uses:
// each joint k is its unit axis u_k and a point b_k on that axis, both in the base frame with
// every joint at zero, and the tip's pose at zero. Forward kinematics is the product of the
// joints' screw motions about those home axes (product of exponentials).

#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "twin/core/geometry.h"

namespace props {

enum class JointType { kRevolute, kPrismatic };

const char* toString(JointType type);

struct JointLimits {
  // Radians for revolute joints, metres for prismatic ones. A continuous joint is unbounded.
  bool bounded = true;
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  double velocity = 0.0;  // rad/s or m/s; 0 when the URDF gives none
  double effort = 0.0;    // N m or N
};

struct ZrpJoint {
  std::string name;
  JointType type = JointType::kRevolute;
  Vec3 u_B = Vec3::UnitZ();  // unit axis, base frame, q = 0
  Vec3 b_B = Vec3::Zero();   // a point on the axis, base frame, q = 0
  JointLimits limits;
};

// A constant model: it may serve many threads at once.
struct KinematicChain {
  std::string base_link;
  std::string tip_link;
  std::vector<ZrpJoint> joints;
  Iso3 X_BT0 = Iso3::Identity();  // tip pose in the base frame at q = 0

  int dof() const { return static_cast<int>(joints.size()); }
};

// The screw motion of joint j by q_j, as a rigid transform of the base frame.
Iso3 jointScrew(const ZrpJoint& joint, double q);

// Tip pose X_BT(q) = e^[xi_1 q_1] ... e^[xi_n q_n] X_BT0. Throws std::invalid_argument when
// q.size() differs from dof() ("expected N joint values, got M").
Iso3 forwardKinematics(const KinematicChain& chain, const Eigen::VectorXd& q);

// The product of the first k screws (k = 0 gives identity): what moves a link after joint k-1.
Iso3 screwProduct(const KinematicChain& chain, const Eigen::VectorXd& q, int k);

// Geometric Jacobian of the tip origin in the base frame, rows [v; w] (linear on top, as KDL):
// column k is [u_k x (p_tip - b_k); u_k] for a revolute joint, [u_k; 0] for a prismatic one,
// with u_k, b_k moved by the joints before k. J is resized to 6 x dof.
void jacobian(const KinematicChain& chain, const Eigen::VectorXd& q,
              Eigen::Matrix<double, 6, Eigen::Dynamic>& J);

// Both at once, from one pass over the screws (what Newton's method needs each step).
void forwardKinematicsAndJacobian(const KinematicChain& chain, const Eigen::VectorXd& q, Iso3& X_BT,
                                  Eigen::Matrix<double, 6, Eigen::Dynamic>& J);

// The middle of each joint's range (0 for an unbounded joint): the neutral seed.
Eigen::VectorXd midRange(const KinematicChain& chain);

// The arm's home, the one meaning of the word: where the program starts and ends, where the
// pictures "at home" show the arm, the layout's and the planner's seed. `home` (the scenario's
// robot.home, one value per joint) when given, else the middle of each joint's range.
Eigen::VectorXd armHome(const KinematicChain& chain, const std::vector<double>& home);

// A configuration drawn uniformly within the joint limits, each narrowed by `margin` at both ends
// ([-pi, pi] for an unbounded joint): the one sampler of tests, benchmarks and calibration. One
// draw of `rng` a joint, in joint order.
Eigen::VectorXd randomConfiguration(const KinematicChain& chain, std::mt19937_64& rng,
                                    double margin = 0.0);

// True when every q_k lies within its limits (unbounded joints always do).
bool withinLimits(const KinematicChain& chain, const Eigen::VectorXd& q);

}  // namespace props
