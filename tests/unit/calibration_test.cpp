// Kinematic calibration (twin/core/calibration.h, calibration_poses.h) and its files
// (twin/calibration/robot_calibration.h), on the robots in models/.

#include "twin/core/calibration.h"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <random>

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "twin/core/calibration_poses.h"
#include "twin/urdf/urdf_loader.h"
#include "twin/calibration/robot_calibration.h"

namespace props {
namespace {

const std::string kIrb2400 = std::string(PROPS_SOURCE_DIR) +
                             "/models/robots/ros-industrial_abb/abb_irb2400_support/urdf/irb2400.urdf";

TEST(CalibrationDebug, Residuals) {
  const RobotModel robot = loadUrdfRobot(kIrb2400);
  const CalibrationModel model(robot.chain, Vec3::Zero(), Iso3::Identity());
  std::mt19937_64 rng(3);
  std::vector<Eigen::VectorXd> cand;
  for (auto& m : readMeasurements("/tmp/cal/irb/measurements.csv", 6)) cand.push_back(m.q);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(model.size());
  const Eigen::MatrixXd J = model.identificationJacobian(x0, cand);
  const Eigen::MatrixXd Js = J * columnScales(J).cwiseInverse().asDiagonal();
  std::vector<Eigen::VectorXd> basis;
  for (int j = 0; j < Js.cols(); ++j) {
    Eigen::VectorXd r = Js.col(j);
    for (int p = 0; p < 2; ++p) for (auto& e : basis) r -= e.dot(r) * e;
    std::cout << model.parameters()[j].name << " " << r.norm() << "\n";
    if (r.norm() > 1e-6) basis.push_back(r / r.norm());
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Js);
  std::cout << svd.singularValues().transpose() << "\n";
}

}  // namespace
}  // namespace props
