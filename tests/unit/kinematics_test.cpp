// ZRP forward kinematics and the Jacobian (twin/core/kinematics.h).

#include "twin/core/kinematics.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "twin/core/robot.h"

namespace props {
namespace {

// A planar 2R arm in the xy plane (links 1.0 and 0.5) with a prismatic joint along z on top:
// every pose has a closed form to compare with.
KinematicChain planarArm() {
  KinematicChain c;
  c.base_link = "base";
  c.tip_link = "tip";
  ZrpJoint j1{"j1", JointType::kRevolute, Vec3::UnitZ(), Vec3::Zero(), {}};
  ZrpJoint j2{"j2", JointType::kRevolute, Vec3::UnitZ(), Vec3(1.0, 0, 0), {}};
  ZrpJoint j3{"j3", JointType::kPrismatic, Vec3::UnitZ(), Vec3(1.5, 0, 0), {}};
  j1.limits = {true, -3.0, 3.0, 1.0, 1.0};
  j2.limits = {true, -2.0, 2.0, 1.0, 1.0};
  j3.limits = {true, 0.0, 0.3, 0.1, 1.0};
  c.joints = {j1, j2, j3};
  c.X_BT0.translation() = Vec3(1.5, 0, 0);
  return c;
}

TEST(Kinematics, PlanarArmMatchesClosedForm) {
  const KinematicChain c = planarArm();
  for (double a : {-2.0, 0.0, 0.7}) {
    for (double b : {-1.5, 0.3}) {
      Eigen::VectorXd q(3);
      q << a, b, 0.2;
      const Iso3 X = forwardKinematics(c, q);
      const Vec3 p(std::cos(a) + 0.5 * std::cos(a + b), std::sin(a) + 0.5 * std::sin(a + b), 0.2);
      EXPECT_LT((X.translation() - p).norm(), 1e-15);
      EXPECT_NEAR(rotationDistance(X.linear(), rotationAbout(Vec3::UnitZ(), a + b)), 0.0, 1e-15);
    }
  }
}

TEST(Kinematics, SizeMismatchSaysExpectedAndGot) {
  try {
    forwardKinematics(planarArm(), Eigen::VectorXd::Zero(2));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "expected 3 joint values, got 2");
  }
}

TEST(Kinematics, JacobianMatchesFiniteDifferences) {
  // A 6R arm with skew axes, so every column is exercised.
  KinematicChain c;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 6; ++k) {
    ZrpJoint j;
    j.name = "j" + std::to_string(k);
    j.type = k == 2 ? JointType::kPrismatic : JointType::kRevolute;
    j.u_B = Vec3(u(rng), u(rng), u(rng)).normalized();
    j.b_B = Vec3(u(rng), u(rng), u(rng));
    c.joints.push_back(j);
  }
  c.X_BT0 = poseFromXyzRpy(Vec3(0.4, 0.1, 1.2), Vec3(0.1, 0.2, 0.3));
  Eigen::VectorXd q(6);
  q << 0.3, -0.4, 0.05, 1.1, -0.7, 2.0;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;
  jacobian(c, q, J);
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp[k] += h;
    qm[k] -= h;
    const Iso3 Xp = forwardKinematics(c, qp), Xm = forwardKinematics(c, qm);
    const Vec3 v = (Xp.translation() - Xm.translation()) / (2 * h);
    const Eigen::AngleAxisd dR(Xp.linear() * Xm.linear().transpose());
    const Vec3 w = dR.axis() * dR.angle() / (2 * h);
    EXPECT_LT((J.col(k).head<3>() - v).norm(), 1e-8) << "column " << k;
    EXPECT_LT((J.col(k).tail<3>() - w).norm(), 1e-8) << "column " << k;
  }
}

TEST(Kinematics, WithinLimitsRespectsBoundsAndContinuousJoints) {
  KinematicChain c = planarArm();
  Eigen::VectorXd q(3);
  q << 0.0, 0.0, 0.1;
  EXPECT_TRUE(withinLimits(c, q));
  q[2] = 0.4;
  EXPECT_FALSE(withinLimits(c, q));
  q[2] = 0.1;
  q[0] = 10.0;
  EXPECT_FALSE(withinLimits(c, q));
  c.joints[0].limits.bounded = false;
  EXPECT_TRUE(withinLimits(c, q));
}

TEST(Kinematics, LinkPosesFollowTheirJoints) {
  RobotModel robot;
  robot.chain = planarArm();
  RobotLink base, l1, l2;
  base.name = "base";
  l1.name = "l1";
  l1.moved_by = 0;
  l2.name = "l2";
  l2.moved_by = 1;
  l2.X_BL0.translation() = Vec3(1.0, 0, 0);
  robot.links = {base, l1, l2};
  Eigen::VectorXd q(3);
  q << 0.5, 0.25, 0.0;
  std::vector<Iso3> X_BL;
  robot.linkPoses(q, X_BL);
  ASSERT_EQ(X_BL.size(), 3u);
  EXPECT_LT((X_BL[0].matrix() - Iso3::Identity().matrix()).norm(), 1e-15);
  EXPECT_NEAR(rotationDistance(X_BL[1].linear(), rotationAbout(Vec3::UnitZ(), 0.5)), 0.0, 1e-15);
  EXPECT_LT((X_BL[2].translation() - Vec3(std::cos(0.5), std::sin(0.5), 0)).norm(), 1e-15);
  EXPECT_NEAR(rotationDistance(X_BL[2].linear(), rotationAbout(Vec3::UnitZ(), 0.75)), 0.0, 1e-15);
}

TEST(Kinematics, WristDistancesOfSphericalAndOffsetWrists) {
  KinematicChain c;
  for (int k = 0; k < 3; ++k)
    c.joints.push_back({"j", JointType::kRevolute, Vec3::Zero(), Vec3::Zero(), {}});
  c.joints[0].u_B = Vec3::UnitX();
  c.joints[1].u_B = Vec3::UnitY();
  c.joints[2].u_B = Vec3::UnitX();
  EXPECT_TRUE(wristAxisDistances(c).spherical());
  c.joints[1].b_B = Vec3(0.5, 0.0, 0.035);
  c.joints[2].b_B = Vec3(0.6, 0.025, 0.055);
  const WristAxisDistances w = wristAxisDistances(c);
  EXPECT_NEAR(w.d45, 0.035, 1e-15);
  EXPECT_NEAR(w.d56, 0.020, 1e-15);
  EXPECT_NEAR(w.d46, std::hypot(0.025, 0.055), 1e-15);
  EXPECT_FALSE(w.spherical());
}

TEST(Kinematics, WithinLimitsRejectsValuesBelowTheLowerBound) {
  // Each bound is checked on its own: a value just below the lower one is outside, the bounds
  // themselves inside.
  const KinematicChain c = planarArm();
  Eigen::VectorXd q(3);
  q << -3.0, -2.0, 0.0;
  EXPECT_TRUE(withinLimits(c, q));
  q[2] = -0.01;
  EXPECT_FALSE(withinLimits(c, q));
  q[2] = 0.0;
  q[0] = -3.01;
  EXPECT_FALSE(withinLimits(c, q));
}

}  // namespace
}  // namespace props
