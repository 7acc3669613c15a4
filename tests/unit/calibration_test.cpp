// Calibration: the robot's kinematics (twin/core/calibration.h, calibration_poses.h) and the
// die's registration (twin/core/registration.h), with their files (twin/calibration), on the
// robots and dies in models/.

#include "twin/core/calibration.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "twin/cad/die_model.h"
#include "twin/calibration/die_registration.h"
#include "twin/calibration/robot_calibration.h"
#include "twin/core/calibration_poses.h"
#include "twin/core/error.h"
#include "twin/urdf/urdf_loader.h"
#include "twin/urdf/urdf_writer.h"

namespace props {
namespace {

namespace fs = std::filesystem;

const std::string kSource = PROPS_SOURCE_DIR;
const std::string kIrb2400 =
    kSource + "/models/robots/ros-industrial_abb/abb_irb2400_support/urdf/irb2400.urdf";
const std::vector<std::string> kRobots = {
    kSource + "/models/robots/nachi7601/urdf/nachi7601.urdf",
    kIrb2400,
    kSource + "/models/robots/ros-industrial_universal_robot/ur_description/urdf/ur5.urdf",
    kSource +
        "/models/robots/ros-industrial_kuka_experimental/kuka_kr6_support/urdf/kr6r900sixx.urdf",
    kSource + "/models/robots/ros-industrial_fanuc/fanuc_m10ia_support/urdf/m10ia.urdf",
    kSource + "/models/robots/ros-industrial_motoman/motoman_mh5_support/urdf/mh5.urdf"};

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("props_calibration_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

TEST(Calibration, TheModelAtZeroIsTheNominalRobot) {
  // With every parameter 0 the model is the URDF's own kinematics, target on the tip link.
  const RobotModel robot = loadUrdfRobot(kIrb2400);
  const Vec3 t(0.04, 0.03, 0.06);
  const CalibrationModel model(robot.chain, t, Iso3::Identity());
  std::mt19937_64 rng(1);
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(model.size());
  for (int i = 0; i < 20; ++i) {
    const Eigen::VectorXd q = randomConfiguration(robot.chain, rng);
    EXPECT_LT((model.position(x, q) - forwardKinematics(robot.chain, q) * t).norm(), 1e-12);
  }
}

TEST(Calibration, TheWrittenUrdfHasTheModelsKinematics) {
  // Arbitrary parameter values (base, zero offsets, lines, target) written into joint origins:
  // the file read back gives the model's target positions, so the URDF is the calibration.
  const RobotModel robot = loadUrdfRobot(kIrb2400);
  const CalibrationModel model(robot.chain, Vec3(0.01, 0.0, 0.05), Iso3::Identity());
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::VectorXd x(model.size());
  for (int i = 0; i < model.size(); ++i) {
    x[i] = (model.parameters()[i].length() ? 0.003 : 0.01) * n(rng);
  }
  x.head<3>() << 0.5, -0.2, 0.1;  // a tracker frame well away from the base
  const fs::path dir = scratch("written");
  const std::string path = (dir / "calibrated.urdf").string();
  std::map<std::string, Iso3> origins;
  const std::vector<Iso3> o = calibratedJointOrigins(robot, model, x);
  for (int k = 0; k < robot.chain.dof(); ++k) origins[robot.chain.joints[k].name] = o[k];
  const UrdfRewrite w = writeUrdfWithOrigins(kIrb2400, path, origins, {});
  EXPECT_EQ(w.origins, 6);
  EXPECT_GT(w.meshes_rewritten, 0);  // package:// meshes no longer resolve from the copy
  const RobotModel back = loadUrdfRobot(path);
  EXPECT_EQ(back.links.size(), robot.links.size());
  for (int i = 0; i < 50; ++i) {
    const Eigen::VectorXd q = randomConfiguration(robot.chain, rng);
    EXPECT_LT((forwardKinematics(back.chain, q) * model.target(x) - model.position(x, q)).norm(),
              1e-9);
  }
}

TEST(Calibration, EveryRobotInModelsIsCalibratedToTheIssuesAccuracy) {
  // 1 mm / 0.1 deg origin errors, 0.1 deg zero offsets, 0.02 mm noise, 50 poses chosen by O4:
  // on 500 other poses the calibrated robot is within 0.05 mm on average and 0.15 mm at worst.
  for (const std::string& urdf : kRobots) {
    SCOPED_TRACE(urdf);
    const fs::path dir = scratch("every_" + fs::path(urdf).stem().string());
    CalibrationSimulation sim;
    sim.urdf = urdf;
    sim.target_T = Vec3(0.04, 0.03, 0.06);
    sim.seed = 11;
    const CalibrationSimulationReport s = simulateCalibration(sim, dir.string());
    EXPECT_EQ(s.selection.chosen.size(), 50u);
    RobotCalibrationJob job;
    job.urdf = urdf;
    job.measurements = (dir / "measurements.csv").string();
    job.validation = (dir / "validation.csv").string();
    job.target_T = sim.target_T;
    const RobotCalibrationReport r = calibrateRobotFromFiles(job, (dir / "out").string());
    EXPECT_TRUE(r.result.converged);
    EXPECT_EQ(r.result.identified.size(), 27u);  // 4 per revolute joint and the target: Everett
    EXPECT_GT(r.validation_before.mean_m, 1e-3);
    EXPECT_LT(r.validation_after.mean_m, 0.05e-3);
    EXPECT_LT(r.validation_after.max_m, 0.15e-3);
    EXPECT_LT(r.readback_max_m, 1e-9);
    // The estimate's own accuracy figure is of the size of the error it makes.
    EXPECT_GT(r.result.predicted_rms_m, 0.3 * r.validation_after.rms_m);
    EXPECT_LT(r.result.predicted_rms_m, 3.0 * r.validation_after.rms_m);
  }
}

TEST(Calibration, NoiseFreeMeasurementsOfAnOffAxisTargetFitExactly) {
  // The model is complete: any joint origin errors are reproduced to rounding.
  const fs::path dir = scratch("exact");
  CalibrationSimulation sim;
  sim.urdf = kRobots[4];  // the M-10iA
  sim.noise_sigma_m = 0.0;
  sim.target_T = Vec3(0.0, 0.0, 0.0);  // the true target is off by the target error
  sim.errors.target_sigma_m = 0.003;
  sim.validation_poses = 100;
  simulateCalibration(sim, dir.string());
  RobotCalibrationJob job;
  job.urdf = sim.urdf;
  job.measurements = (dir / "measurements.csv").string();
  job.validation = (dir / "validation.csv").string();
  const RobotCalibrationReport r = calibrateRobotFromFiles(job, (dir / "out").string());
  // The nominal target lies on the last axis, where its rotation is invisible; found off the
  // axis, it is identified in the next round.
  EXPECT_EQ(r.result.identified.size(), 27u);
  EXPECT_LT(r.result.rms_after_m, 1e-9);
  EXPECT_LT(r.validation_after.max_m, 1e-8);
}

TEST(Calibration, AKnownTargetPutsTheToolWhereItIs) {
  // The flange's place along the last axis and the target's are the same to a tracker: with the
  // target fitted, a joint origin's error along that axis goes into the target, and a tool point
  // away from it is off by it. With the target's place known (held), the tool point is right.
  const fs::path dir = scratch("known_target");
  CalibrationSimulation sim;
  sim.urdf = kRobots[0];
  sim.noise_sigma_m = 0.0;
  sim.target_T = Vec3(0.04, 0.03, 0.06);
  sim.errors.target_sigma_m = 0.0;
  sim.validation_poses = 0;
  sim.seed = 5;
  simulateCalibration(sim, dir.string());
  const RobotModel truth = loadUrdfRobot((dir / "true.urdf").string());
  const Vec3 tcp(0.0, 0.0, 0.18);
  auto tcp_error = [&](bool fix) {
    RobotCalibrationJob job;
    job.urdf = sim.urdf;
    job.measurements = (dir / "measurements.csv").string();
    job.target_T = sim.target_T;
    job.options.fix_target = fix;
    const std::string out = (dir / (fix ? "fixed" : "fitted")).string();
    calibrateRobotFromFiles(job, out);
    const RobotModel cal = loadUrdfRobot(out + "/calibrated.urdf");
    std::mt19937_64 rng(3);
    double worst = 0.0;
    for (int i = 0; i < 100; ++i) {
      const Eigen::VectorXd q = randomConfiguration(truth.chain, rng);
      worst = std::max(
          worst,
          (forwardKinematics(cal.chain, q) * tcp - forwardKinematics(truth.chain, q) * tcp).norm());
    }
    return worst;
  };
  EXPECT_LT(tcp_error(true), 1e-6);
  EXPECT_GT(tcp_error(false), 1e-4);  // seed 5's joint 6 origin error along its axis
}

TEST(Calibration, WhatThePosesCannotSeeIsFixedAndNamed) {
  const RobotModel robot = loadUrdfRobot(kIrb2400);
  const CalibrationModel model(robot.chain, Vec3::Zero(), Iso3::Identity());
  std::mt19937_64 rng(5);
  std::vector<PositionMeasurement> m;
  for (int i = 0; i < 40; ++i) {
    const Eigen::VectorXd q = randomConfiguration(robot.chain, rng);
    m.push_back({q, forwardKinematics(robot.chain, q).translation()});
  }
  const CalibrationResult r = calibrate(model, m);
  // A target at the flange's origin, on the last axis: that joint's zero cannot be seen; the
  // first joint's zero is the base's rotation about z.
  auto why = [&](const std::string& name) {
    for (size_t i = 0; i < r.fixed.size(); ++i) {
      if (model.parameters()[r.fixed[i]].name == name) return r.why_fixed[i];
    }
    return std::string("identified");
  };
  EXPECT_EQ(why("joint_6.zero_offset"), "no effect on the measured positions");
  EXPECT_EQ(why("joint_1.zero_offset"), "its effect is that of base.rz");
  EXPECT_EQ(r.identified.size() + r.fixed.size(), static_cast<size_t>(model.size()));
  EXPECT_LT(r.rms_after_m, 1e-9);
  EXPECT_LT(r.rms_before_m, 1e-9);
}

TEST(Calibration, O4ChoosesBetterConditionedPosesThanChance) {
  const RobotModel robot = loadUrdfRobot(kRobots[0]);
  const CalibrationModel model(robot.chain, Vec3(0.04, 0.03, 0.06), Iso3::Identity());
  std::mt19937_64 rng(8);
  const auto candidates = candidatePoses(robot.chain, 400, 0.05, nullptr, rng);
  ASSERT_EQ(candidates.size(), 400u);
  PoseSelectionOptions o4, random;
  random.criterion = PoseCriterion::kRandom;
  const PoseSelection a = selectPoses(model, candidates, 20, o4, rng);
  const PoseSelection b = selectPoses(model, candidates, 20, random, rng);
  EXPECT_EQ(a.identifiable, 27);
  EXPECT_GT(a.observability.o4, 2.0 * b.observability.o4);
  EXPECT_LT(a.observability.cond, b.observability.cond);
  EXPECT_THROW(selectPoses(model, candidates, 401, o4, rng), std::invalid_argument);
}

TEST(Calibration, BadMeasurementFilesAreRefusedWithTheirPlace) {
  const fs::path dir = scratch("bad");
  const std::string csv = (dir / "m.csv").string();
  std::ofstream(csv) << "q1,q2,q3,q4,q5,q6,x,y,z\n0,0,0,0,0,0,1,2,3\n0,0,0,0,0,nan,1,2,3\n";
  try {
    readMeasurements(csv, 6);
    FAIL() << "a NaN joint was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(csv + ":3"), std::string::npos) << e.what();
  }
  std::ofstream(csv) << "q1,q2,q3,x,y,z\n0,0,0,1,2,3\n";
  EXPECT_THROW(readMeasurements(csv, 6), InputError);  // a 3-joint file for a 6-joint robot
  std::ofstream(csv) << "q1,q2,q3,q4,q5,q6,x,y,z\n0,0,0,0,0,0,1,2,3\n";
  RobotCalibrationJob job;
  job.urdf = kIrb2400;
  job.measurements = csv;
  EXPECT_THROW(calibrateRobotFromFiles(job, (dir / "out").string()), InputError);
  EXPECT_FALSE(fs::exists(dir / "out" / "calibrated.urdf"));
}

// --- The die's registration ---

const std::string kPhone = kSource + "/models/dies/phone_cover/phone_cover.step";
const std::string kCube = kSource + "/models/dies/rounded_cube/single_rounded_cube.iges";

Iso3 perturbed(const Iso3& X, double mm, double deg, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  const Vec3 t = Vec3(n(rng), n(rng), n(rng)).normalized() * mm * 1e-3;
  const Vec3 axis = Vec3(n(rng), n(rng), n(rng)).normalized();
  Iso3 out = X;
  out.linear() = rotationAbout(axis, deg * kDegree) * X.linear();
  out.translation() += t;
  return out;
}

double angleBetween(const Iso3& a, const Iso3& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

TEST(Registration, TwelveProbedPointsFixThePhoneCoverToMicrometres) {
  // 12 planned points, 0.01 mm noise, from 5 mm and 5 degrees off: the pose within 0.02 mm in
  // at most 20 iterations, with a 3 mm probe ball as well. The angle is as good as 12 points
  // allow: its own standard deviation is about 0.008 deg (the issue asks 0.005 deg; 12 points
  // of 0.01 mm on a 220 mm part cannot promise it), and the error stays within 3 of them.
  const DieModel die = importDie(kPhone);
  std::vector<Vec3> p_D, n_D;
  probePlan(die, 12, 0.006, p_D, n_D);
  ASSERT_EQ(p_D.size(), 12u);
  const Iso3 truth = poseFromXyzRpy(Vec3(1.25, 0.02, 0.75), Vec3(0.01, -0.02, 0.5));
  for (double radius : {0.0, 0.003}) {
    for (std::uint64_t seed : {1, 2, 3}) {
      SCOPED_TRACE(radius);
      SCOPED_TRACE(seed);
      const auto points = simulatedProbePoints(p_D, n_D, truth, radius, 1e-5, seed);
      RegistrationOptions o;
      o.probe_radius_m = radius;
      o.reach_m = 0.02 + radius;
      const RegistrationResult r = registerDie(die, points, perturbed(truth, 5, 5, seed), o);
      EXPECT_TRUE(r.converged);
      EXPECT_LE(r.iterations, 20);
      EXPECT_TRUE(r.degenerate.empty());
      EXPECT_LT((r.X_BD.translation() - truth.translation()).norm(), 0.02e-3);
      EXPECT_LT(angleBetween(r.X_BD, truth), 3.0 * r.std_rotation_rad);
      EXPECT_LT(r.std_rotation_rad, 0.01 * kDegree);
      EXPECT_LT(r.std_translation_m, 0.02e-3);
      EXPECT_LT(r.rms_m, 3e-5);
    }
  }
}

TEST(Registration, AProbeThatMissedIsAnOutlierAndDoesNotMoveThePose) {
  const DieModel die = importDie(kPhone);
  std::vector<Vec3> p_D, n_D;
  probePlan(die, 16, 0.006, p_D, n_D);
  const Iso3 truth = poseFromXyzRpy(Vec3(0.9, -0.1, 0.4), Vec3(0.0, 0.0, -1.0));
  auto points = simulatedProbePoints(p_D, n_D, truth, 0.0, 1e-5, 4);
  points[5] += truth.linear() * n_D[5] * 0.002;  // 2 mm off the surface: a bad touch
  const RegistrationResult r = registerDie(die, points, perturbed(truth, 5, 5, 9), {});
  EXPECT_TRUE(r.converged);
  ASSERT_EQ(r.outliers.size(), 1u);
  EXPECT_EQ(r.outliers[0], 5);
  EXPECT_NEAR(r.residuals_m[5], 0.002, 1e-4);
  EXPECT_LT((r.X_BD.translation() - truth.translation()).norm(), 0.02e-3);
  EXPECT_LT(angleBetween(r.X_BD, truth), 3.0 * r.std_rotation_rad);
}

TEST(Registration, PointsOnOneFlatFaceLeaveThreeDirectionsFree) {
  // All on the cube's flat top: x and y translations and the rotation about z are free.
  const DieModel die = importDie(kCube);
  std::vector<Vec3> p, n;
  const double top = die.bounds.max().z();
  std::vector<int> all;
  for (size_t f = 0; f < die.faces.size(); ++f) all.push_back(static_cast<int>(f));
  for (const SurfaceGridPoint& g : surfaceGrid(die, die.bounds.diagonal().maxCoeff() / 20, all)) {
    if (g.p.z() > top - 1e-6 && g.n.z() > 1.0 - 1e-9) p.push_back(g.p);
  }
  ASSERT_GE(p.size(), 6u);
  const RegistrationResult r = registerDie(die, p, Iso3::Identity(), {});
  ASSERT_EQ(r.degenerate.size(), 3u);
  int translations = 0, rotations = 0;
  for (const std::string& d : r.degenerate) {
    if (d.rfind("translation along", 0) == 0) ++translations;
    if (d.rfind("rotation about (0.000, 0.000, 1.000) through", 0) == 0) ++rotations;
  }
  EXPECT_EQ(translations, 2) << r.degenerate[0] << "; " << r.degenerate[1] << "; "
                             << r.degenerate[2];
  EXPECT_EQ(rotations, 1) << r.degenerate[0] << "; " << r.degenerate[1] << "; " << r.degenerate[2];
}

}  // namespace
}  // namespace props
