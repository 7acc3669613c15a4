#include "twin/core/robot.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace props {

void RobotModel::linkPoses(const Eigen::VectorXd& q, std::vector<Iso3>& X_BL) const {
  if (q.size() != chain.dof()) {
    throw std::invalid_argument("expected " + std::to_string(chain.dof()) + " joint values, got " +
                                std::to_string(q.size()));
  }
  X_BL.resize(links.size());
  // Links are stored in chain order (moved_by never decreases), so one pass of screws serves all.
  Iso3 X = Iso3::Identity();
  int applied = 0;
  for (std::size_t i = 0; i < links.size(); ++i) {
    while (applied <= links[i].moved_by) {
      X = X * jointScrew(chain.joints[applied], q[applied]);
      ++applied;
    }
    X_BL[i] = X * links[i].X_BL0;
  }
}

bool WristAxisDistances::spherical(double tolerance) const {
  return d45 <= tolerance && d56 <= tolerance && d46 <= tolerance;
}

WristAxisDistances wristAxisDistances(const KinematicChain& chain) {
  WristAxisDistances w;
  const int n = chain.dof();
  if (n < 3) {
    w.d45 = w.d56 = w.d46 = std::numeric_limits<double>::quiet_NaN();
    return w;
  }
  const ZrpJoint& a = chain.joints[n - 3];
  const ZrpJoint& b = chain.joints[n - 2];
  const ZrpJoint& c = chain.joints[n - 1];
  w.d45 = lineDistance(a.u_B, a.b_B, b.u_B, b.b_B);
  w.d56 = lineDistance(b.u_B, b.b_B, c.u_B, c.b_B);
  w.d46 = lineDistance(a.u_B, a.b_B, c.u_B, c.b_B);
  return w;
}

}  // namespace props
