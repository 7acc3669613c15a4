// Forward kinematics and the Jacobian against KDL (a test-only reference): every robot in
// models/robots, a synthetic chain of awkward URDF conventions, and any URDFs listed in the
// environment variable PROPS_EXTRA_URDFS (colon separated), on 1,000 random configurations
// within the joint limits each: position within 1e-9 m, rotation within 1e-9 rad.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include "twin/urdf/urdf_loader.h"

namespace props {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> referenceUrdfs() {
  std::vector<std::string> files;
  for (const auto& e :
       fs::recursive_directory_iterator(std::string(PROPS_SOURCE_DIR) + "/models/robots")) {
    if (e.path().extension() == ".urdf") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  files.push_back(std::string(PROPS_TEST_DATA) + "/convention_arm.urdf");
  if (const char* extra = std::getenv("PROPS_EXTRA_URDFS")) {
    std::stringstream ss(extra);
    std::string f;
    while (std::getline(ss, f, ':')) {
      if (!f.empty()) files.push_back(f);
    }
  }
  return files;
}

class KdlReference : public ::testing::TestWithParam<std::string> {};

TEST_P(KdlReference, FkAndJacobianAgreeOnRandomConfigurations) {
  const std::string file = GetParam();
  const RobotModel robot = loadUrdfRobot(file);
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(file, tree)) << file;
  KDL::Chain chain;
  ASSERT_TRUE(tree.getChain(robot.chain.base_link, robot.chain.tip_link, chain)) << file;
  ASSERT_EQ(static_cast<int>(chain.getNrOfJoints()), robot.chain.dof()) << file;
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);

  std::mt19937 rng(20261213);
  constexpr double kPi = 3.14159265358979323846;
  const int n = robot.chain.dof();
  double worst_p = 0.0, worst_r = 0.0, worst_j = 0.0;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;
  for (int trial = 0; trial < 1000; ++trial) {
    Eigen::VectorXd q(n);
    KDL::JntArray qk(n);
    for (int k = 0; k < n; ++k) {
      const JointLimits& lim = robot.chain.joints[k].limits;
      std::uniform_real_distribution<double> u(lim.bounded ? lim.lower : -kPi,
                                               lim.bounded ? lim.upper : kPi);
      q[k] = qk(k) = u(rng);
    }
    KDL::Frame F;
    ASSERT_GE(fk.JntToCart(qk, F), 0);
    const Iso3 X = forwardKinematics(robot.chain, q);
    Mat3 R_kdl;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) R_kdl(i, j) = F.M(i, j);
    }
    const Vec3 p_kdl(F.p.x(), F.p.y(), F.p.z());
    worst_p = std::max(worst_p, (X.translation() - p_kdl).norm());
    worst_r = std::max(worst_r, rotationDistance(X.linear(), R_kdl));

    KDL::Jacobian Jk(n);
    ASSERT_GE(jac.JntToJac(qk, Jk), 0);
    jacobian(robot.chain, q, J);
    for (int c = 0; c < n; ++c) {
      for (int r = 0; r < 6; ++r) worst_j = std::max(worst_j, std::abs(J(r, c) - Jk(r, c)));
    }
  }
  EXPECT_LT(worst_p, 1e-9) << file;
  EXPECT_LT(worst_r, 1e-9) << file;
  EXPECT_LT(worst_j, 1e-9) << file;
  std::printf(
      "%s: %d joints, worst |dp| %.3g m, |dR| %.3g rad, |dJ| %.3g over 1000 configurations\n",
      fs::path(file).filename().c_str(), n, worst_p, worst_r, worst_j);
}

std::string testName(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = fs::path(info.param).stem().string() + "_" + std::to_string(info.index);
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(Robots, KdlReference, ::testing::ValuesIn(referenceUrdfs()), testName);

}  // namespace
}  // namespace props
