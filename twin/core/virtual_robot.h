#pragma once
// The near-position method (Kang & Kim 1991): the real arm with its wrist link shifts set to
// zero is a "virtual simple robot" whose last three axes meet in one point, so its inverse
// kinematics has a closed form. Derived from the ZRP description alone: axes 5 and 6 are moved,
// parallel to themselves, to pass through the point W of axis 4 nearest axis 5. Rotations are
// untouched, so the virtual and the real arm have the same orientation at every q and differ
// only in position by the wrist shifts, which the position-deviation correction removes.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "twin/core/kinematics.h"

namespace props {

// A solution branch: shoulder front/back, elbow up/down, wrist flip/noflip.
struct ArmConfig {
  bool front = true;
  bool up = true;
  bool noflip = true;

  std::string name() const;  // "front-up-noflip" ...
  bool operator==(const ArmConfig& o) const {
    return front == o.front && up == o.up && noflip == o.noflip;
  }
  bool operator!=(const ArmConfig& o) const { return !(*this == o); }
};

// Parses "front-up-noflip" and its seven siblings; nullopt when the name is not one of them.
std::optional<ArmConfig> parseArmConfig(const std::string& name);
std::vector<std::string> allArmConfigNames();

struct VirtualSolution {
  Eigen::Matrix<double, 6, 1> q;
  ArmConfig config;
  bool exact = true;  // false: the nearest approach to a target out of the virtual reach
};

class VirtualRobot {
 public:
  // Throws std::invalid_argument unless the chain has 6 revolute joints with axes 4 and 5 not
  // parallel and a wrist that can be made spherical; check applicable() first.
  explicit VirtualRobot(const KinematicChain& chain);

  static bool applicable(const KinematicChain& chain);

  // Every analytic solution (up to 8) of the virtual robot for the tip pose X_BT, with the
  // target position moved by `position_shift` (the position-deviation correction), and the
  // nearest approaches of branches just out of its reach (exact = false). Angles are raw (not
  // wrapped into the joint limits).
  // `config` is filled only when with_config (it costs a third of the solve).
  void solve(const Iso3& X_BT, const Vec3& position_shift, std::vector<VirtualSolution>& out,
             bool with_config = true) const;

  // The branch a configuration of the real arm lies on (computed on the virtual geometry).
  ArmConfig configOf(const Eigen::VectorXd& q) const;

  // Shifts of the wrist axes that were set to zero (|b5 - b5'|, |b6 - b6'|), metres.
  double shift5() const { return shift5_; }
  double shift6() const { return shift6_; }
  const Vec3& wristCenter() const { return W_; }
  const Vec3& wristInTip() const { return w_T_; }  // the wrist centre in the tip frame
  const KinematicChain& virtualChain() const { return virtual_; }

 private:
  int solvePosition(const Vec3& p_w, std::array<Eigen::Vector3d, 8>& q123,
                    std::array<bool, 8>& exact) const;
  int solveOrientation(const Mat3& M, std::array<Eigen::Vector3d, 2>& q456) const;

  KinematicChain real_;
  KinematicChain virtual_;
  Vec3 W_ = Vec3::Zero();           // wrist centre, base frame, q = 0
  Vec3 w_T_ = Vec3::Zero();         // wrist centre in the tip frame
  Vec3 reach_dir_ = Vec3::UnitX();  // horizontal direction of the arm at home (shoulder test)
  double shift5_ = 0.0, shift6_ = 0.0;
  double scale_ = 1.0;
  // Position equations A_i cos q2 + B_i sin q2 = C_i, coefficients k0 + kc cos q3 + ks sin q3:
  // rows A1, B1, C1 (less |P|^2), A2, B2, C2 (less z.P).
  double eq_[6][3] = {};
  bool degenerate_ = false;
};

}  // namespace props
