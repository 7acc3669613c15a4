// The inverse kinematics (twin/core/ik.h, virtual_robot.h): the near-position start, the
// deviation-function method, configurations, path mode, and the results for poses that cannot
// be reached. Never timed: the speed is ik-bench's business.

#include "twin/core/ik.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "twin/urdf/urdf_loader.h"

namespace props {
namespace {

const std::string kRobots = std::string(PROPS_SOURCE_DIR) + "/models/robots/";
const std::string kNachi = kRobots + "nachi7601/urdf/nachi7601.urdf";
const std::string kUr5 = kRobots + "ros-industrial_universal_robot/ur_description/urdf/ur5.urdf";
const std::string kIrb = kRobots + "ros-industrial_abb/abb_irb2400_support/urdf/irb2400.urdf";

Eigen::VectorXd randomConfig(const KinematicChain& chain, std::mt19937_64& rng) {
  Eigen::VectorXd q(chain.dof());
  for (int k = 0; k < chain.dof(); ++k) {
    const JointLimits& l = chain.joints[k].limits;
    q[k] = std::uniform_real_distribution<double>(l.bounded ? l.lower : -3.14,
                                                  l.bounded ? l.upper : 3.14)(rng);
  }
  return q;
}

// FK of the answer, independently of the solver's own error report.
void expectSolves(const KinematicChain& chain, const Iso3& X, const IkResult& r, double tol) {
  ASSERT_TRUE(r.ok) << toString(r.status);
  const Iso3 Y = forwardKinematics(chain, r.q);
  EXPECT_LE((Y.translation() - X.translation()).norm(), tol);
  EXPECT_LE(rotationDistance(Y.linear(), X.linear()), tol);
  EXPECT_TRUE(withinLimits(chain, r.q));
}

TEST(VirtualRobot, DerivedFromTheZrpTableAlone) {
  const RobotModel nachi = loadUrdfRobot(kNachi);
  const VirtualRobot v(nachi.chain);
  EXPECT_NEAR(v.shift5(), 0.035, 1e-12);
  EXPECT_NEAR(v.shift6(), std::hypot(0.025, 0.055), 1e-12);
  EXPECT_TRUE(wristAxisDistances(v.virtualChain()).spherical(1e-12));
  const RobotModel irb = loadUrdfRobot(kIrb);
  const VirtualRobot spherical(irb.chain);
  EXPECT_LT(spherical.shift5() + spherical.shift6(), 1e-12);  // already spherical
}

TEST(VirtualRobot, EveryBranchIsFoundInClosedForm) {
  // On the virtual robot itself the closed form is exact: the configuration that made a pose is
  // among the solutions, on its own branch.
  for (const std::string& file : {kNachi, kUr5, kIrb}) {
    const RobotModel robot = loadUrdfRobot(file);
    const VirtualRobot v(robot.chain);
    std::mt19937_64 rng(5);
    std::vector<VirtualSolution> sols;
    int found = 0;
    for (int i = 0; i < 300; ++i) {
      const Eigen::VectorXd q = randomConfig(robot.chain, rng);
      v.solve(forwardKinematics(v.virtualChain(), q), Vec3::Zero(), sols);
      for (const VirtualSolution& s : sols) {
        double gap = 0.0;
        for (int k = 0; k < 6; ++k)
          gap = std::max(gap, std::abs(std::remainder(s.q[k] - q[k], 2 * M_PI)));
        if (gap < 1e-6 && s.exact) {
          ++found;
          EXPECT_EQ(s.config, v.configOf(q));
          break;
        }
      }
    }
    EXPECT_GE(found, 298) << file;
  }
}

TEST(Ik, SphericalWristNeedsNoIteration) {
  const RobotModel robot = loadUrdfRobot(kIrb);
  IkSolver solver(robot.chain);
  std::mt19937_64 rng(2);
  for (int i = 0; i < 100; ++i) {
    const Iso3 X = forwardKinematics(robot.chain, randomConfig(robot.chain, rng));
    const IkResult r = solver.solve(X, midRange(robot.chain), IkOptions{});
    expectSolves(robot.chain, X, r, 1e-9);
    // The closed form is the answer: not one Newton step or deviation sweep after it.
    EXPECT_EQ(r.iterations, 0) << "pose " << i;
    // Without it, the same pose takes iterations (so the check above can tell).
    IkOptions no_closed_form;
    no_closed_form.near_position = false;
    EXPECT_GT(solver.solve(X, midRange(robot.chain), no_closed_form).iterations, 0) << "pose " << i;
  }
}

TEST(Ik, OffsetWristArmsSolveRandomReachablePoses) {
  for (const std::string& file : {kNachi, kUr5}) {
    const RobotModel robot = loadUrdfRobot(file);
    IkSolver solver(robot.chain);
    std::mt19937_64 rng(3);
    for (int i = 0; i < 300; ++i) {
      const Iso3 X = forwardKinematics(robot.chain, randomConfig(robot.chain, rng));
      expectSolves(robot.chain, X, solver.solve(X, midRange(robot.chain), IkOptions{}), 1e-5);
    }
  }
}

TEST(Ik, DeviationMethodAloneConvergesFromTheNearPosition) {
  // Kazerounian's sweeps without the Newton refinement still reach the tolerance.
  const RobotModel robot = loadUrdfRobot(kNachi);
  IkSolver solver(robot.chain);
  IkOptions options;
  options.refine = false;
  options.max_sweeps = 5000;
  options.tolerance = 1e-4;
  std::mt19937_64 rng(4);
  int solved = 0;
  for (int i = 0; i < 20; ++i) {
    const Iso3 X = forwardKinematics(robot.chain, randomConfig(robot.chain, rng));
    const IkResult r = solver.solve(X, midRange(robot.chain), options);
    solved += r.ok;
    EXPECT_GT(r.iterations, 0);
  }
  EXPECT_GE(solved, 18);
}

TEST(Ik, UnreachablePoseIsANotOkResult) {
  const RobotModel robot = loadUrdfRobot(kNachi);
  IkSolver solver(robot.chain);
  Iso3 X = Iso3::Identity();
  X.translation() = Vec3(6.0, 0.0, 1.0);  // far beyond a 1.9 m reach
  IkOptions options;
  options.max_restarts = 2;
  IkResult r;
  EXPECT_NO_THROW(r = solver.solve(X, midRange(robot.chain), options));
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.status, IkStatus::kOutOfReach);
  EXPECT_GT(r.position_error_m, 1.0);
  EXPECT_EQ(r.iterations, 0);  // refused before any iteration
  // The wrist centre is about 6 m out; the arm reaches about 1.9 m from its shoulder.
  EXPECT_GT(r.reach_gap_m, 3.5);
  EXPECT_LT(r.reach_gap_m, 5.0);
  const std::string why = describeIkFailure(r, robot.chain, options.tolerance);
  EXPECT_EQ(why.substr(0, 16), "out of reach by ") << why;
}

TEST(Ik, TheReachTestNeverRefusesAReachablePose) {
  // The shell is a necessary condition: every pose an arm reaches has gap 0, on arms with
  // spherical and with offset wrists, and poses just beyond the shell have a gap.
  for (const std::string& file : {kNachi, kUr5, kIrb}) {
    const RobotModel robot = loadUrdfRobot(file);
    IkSolver solver(robot.chain);
    std::mt19937_64 rng(13);
    double largest_reach = 0.0;
    for (int i = 0; i < 20000; ++i) {
      const Eigen::VectorXd q = randomConfig(robot.chain, rng);
      const Iso3 X = forwardKinematics(robot.chain, q);
      ASSERT_EQ(solver.reachGap(X), 0.0) << file << " " << q.transpose();
      largest_reach = std::max(largest_reach, X.translation().norm());
    }
    Iso3 far = Iso3::Identity();
    far.translation() = Vec3(0, 0, 0.3) + Vec3(1, 1, 0).normalized() * (largest_reach + 0.5);
    EXPECT_GT(solver.reachGap(far), 0.1) << file;
  }
}

TEST(Ik, APoseMetOnlyOutsideTheLimitsNamesTheJoint) {
  // Joint 1 of the Nachi stops at +-170 degrees (or so): a pose made with it at 175 degrees, on
  // that pose's own branch, is met only outside the limit.
  const RobotModel robot = loadUrdfRobot(kNachi);
  IkSolver solver(robot.chain);
  const JointLimits& l1 = robot.chain.joints[0].limits;
  ASSERT_TRUE(l1.bounded);
  Eigen::VectorXd q = midRange(robot.chain);
  q << l1.upper + 0.1, 0.3, -0.2, 0.4, 0.8, 0.2;
  const Iso3 X = forwardKinematics(robot.chain, q);
  IkOptions options;
  options.config = solver.configOf(q);
  options.max_restarts = 2;
  const IkResult r = solver.solve(X, midRange(robot.chain), options);
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.status, IkStatus::kJointLimits) << toString(r.status);
  EXPECT_EQ(r.limit_joint, 0);
  EXPECT_NEAR(r.limit_value, l1.upper + 0.1, 1e-6);
  const std::string why = describeIkFailure(r, robot.chain, options.tolerance);
  EXPECT_NE(why.find(robot.chain.joints[0].name + " would be at"), std::string::npos) << why;
  EXPECT_NE(why.find("outside its limits"), std::string::npos) << why;
}

// A pose 5 mm beyond the Nachi stretched out (inside the reach shell, whose test allows for the
// wrist shifts): every start ends with the arm stretched, where joints 2 and 3 (and the wrist
// about them) move the tool nowhere to first order: kSingular, the joints named.
TEST(Ik, APoseJustBeyondTheStretchedArmIsSingular) {
  const RobotModel robot = loadUrdfRobot(kNachi);
  IkSolver solver(robot.chain);
  Eigen::VectorXd q(6);
  q << 0.0, 0.3, 0.0, 0.0, 0.5, 0.0;
  const Vec3 centre(0.0, 0.0, 0.5);
  double farthest = 0.0, q3 = 0.0;
  for (double a = -3.0; a <= 3.0; a += 0.001) {
    q[2] = a;
    const double d = (forwardKinematics(robot.chain, q).translation() - centre).norm();
    if (d > farthest) farthest = d, q3 = a;
  }
  q[2] = q3;
  Iso3 X = forwardKinematics(robot.chain, q);
  X.translation() += 0.005 * (X.translation() - centre).normalized();
  ASSERT_EQ(solver.reachGap(X), 0.0);  // not caught by the shell
  IkOptions options;
  options.max_restarts = 4;
  const IkResult r = solver.solve(X, midRange(robot.chain), options);
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.status, IkStatus::kSingular) << describeIkFailure(r, robot.chain, 1e-5);
  EXPECT_LT(r.singular_ratio, 1e-4);
  EXPECT_NE(std::find(r.singular_joints.begin(), r.singular_joints.end(), 1),
            r.singular_joints.end());
  EXPECT_NE(std::find(r.singular_joints.begin(), r.singular_joints.end(), 2),
            r.singular_joints.end());
  EXPECT_GT(r.position_error_m, 1e-3);
  const std::string why = describeIkFailure(r, robot.chain, options.tolerance);
  EXPECT_NE(why.find("is singular: joint_2, joint_3"), std::string::npos) << why;
  // In path mode, from the stretched arm: the same reason, the previous joints kept.
  const IkResult step = solver.solveStep(X, q, options);
  EXPECT_EQ(step.status, IkStatus::kSingular);
  EXPECT_TRUE(step.q.isApprox(q));
}

// The UR5 cut at its fifth joint cannot roll about the axis it lacks: the pose of its tip turned
// 0.3 rad is met by no start, at an attempt that is not singular: kNotConverged, its errors named.
TEST(Ik, AFiveJointArmAskedForTheRollItLacksDoesNotConverge) {
  UrdfOptions cut;
  cut.tip_link = "wrist_2_link";
  const RobotModel robot = loadUrdfRobot(kUr5, cut);
  ASSERT_EQ(robot.chain.dof(), 5);
  IkSolver solver(robot.chain);
  Eigen::VectorXd q(5);
  q << 0.3, -1.2, 1.4, -0.9, 0.7;
  Iso3 X = forwardKinematics(robot.chain, q);
  X.linear() = X.linear() * Eigen::AngleAxisd(0.3, Vec3(1, 1, 1).normalized()).toRotationMatrix();
  IkOptions options;
  options.max_restarts = 4;
  const IkResult r = solver.solve(X, q, options);
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.status, IkStatus::kNotConverged) << describeIkFailure(r, robot.chain, 1e-5);
  EXPECT_GT(std::max(r.position_error_m, r.rotation_error_rad), 10.0 * options.tolerance);
  const std::string why = describeIkFailure(r, robot.chain, options.tolerance);
  EXPECT_EQ(why.rfind("no start met the tolerance: position error ", 0), 0u) << why;
}

TEST(Ik, ANotConvergedResultSaysItsErrorAndTheTolerance) {
  IkResult r;
  r.status = IkStatus::kNotConverged;
  r.position_error_m = 1.17e-5;
  r.rotation_error_rad = 3e-7;
  const RobotModel robot = loadUrdfRobot(kIrb);
  EXPECT_EQ(describeIkFailure(r, robot.chain, 1e-5),
            "no start met the tolerance: position error 1.17e-05 m, rotation 3e-07 rad "
            "(tolerance 1e-05)");
}

TEST(Ik, ASweepWhoseOptimumLiesPastALimitStopsAtTheBetterLimit) {
  // Joint 1 must turn to 0.5 rad for the pose, but may only reach [-0.2, 0.1]: on the sinusoid
  // of its deviation the better reachable value is the nearer limit, 0.1, not -0.2.
  RobotModel robot = loadUrdfRobot(kNachi);
  Eigen::VectorXd q_target(6);
  q_target << 0.5, 0.3, -0.2, 0.1, 0.6, 0.2;
  const Iso3 X = forwardKinematics(robot.chain, q_target);
  robot.chain.joints[0].limits.lower = -0.2;
  robot.chain.joints[0].limits.upper = 0.1;
  IkSolver ik(robot.chain);
  Eigen::VectorXd q = q_target;
  q[0] = 0.0;
  ik.deviationSweeps(X, q, 1e-9, 3);
  EXPECT_DOUBLE_EQ(q[0], 0.1);
}

TEST(Ik, PoseAtAJointLimit) {
  const RobotModel robot = loadUrdfRobot(kNachi);
  IkSolver solver(robot.chain);
  Eigen::VectorXd q = midRange(robot.chain);
  q << 0.3, robot.chain.joints[1].limits.lower, 0.4, 0.2, 0.9, -0.5;
  const Iso3 X = forwardKinematics(robot.chain, q);
  expectSolves(robot.chain, X, solver.solve(X, midRange(robot.chain), IkOptions{}), 1e-5);
  q[4] = robot.chain.joints[4].limits.upper;
  const Iso3 Y = forwardKinematics(robot.chain, q);
  expectSolves(robot.chain, Y, solver.solve(Y, midRange(robot.chain), IkOptions{}), 1e-5);
}

TEST(Ik, SingularWristAxesFourAndSixAligned) {
  // q5 = 0 lines up axes 4 and 6 on the spherical-wrist IRB 2400; the Nachi's offset wrist has
  // its own near-singular pose there. Both must solve; the Jacobian is singular (or nearly).
  for (const std::string& file : {kIrb, kNachi}) {
    const RobotModel robot = loadUrdfRobot(file);
    IkSolver solver(robot.chain);
    Eigen::VectorXd q(6);
    q << 0.2, 0.3, -0.2, 0.7, 0.0, -0.4;
    const Iso3 X = forwardKinematics(robot.chain, q);
    expectSolves(robot.chain, X, solver.solve(X, midRange(robot.chain), IkOptions{}), 1e-5);
    // And from a seed right at the singular configuration.
    expectSolves(robot.chain, X, solver.solve(X, q, IkOptions{}), 1e-5);
  }
}

TEST(Ik, AxisStepHoldsThePointAndTheAxisWithTheLeastMotion) {
  // A short step of a tool 180 mm out along the flange's z: the point and the axis are reached
  // within tolerance, the roll is left free (so the step is no longer than the joint change
  // that made the target, plus the capped move towards the middle of the ranges), and a
  // configuration whose wrist is nearly singular (q5 = 0.02) is passed without a half turn.
  const RobotModel robot = loadUrdfRobot(kNachi);
  IkSolver solver(robot.chain);
  Iso3 X_TC = Iso3::Identity();
  X_TC.translation() = Vec3(0, 0, 0.18);
  const Vec3 axis_C = Vec3::UnitZ();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> small(0.0, 0.01);
  const IkOptions options;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd q = randomConfig(robot.chain, rng);
    if (trial % 4 == 0) q[4] = 0.02;
    Eigen::VectorXd q_target = q;
    for (int k = 0; k < 6; ++k) {
      const JointLimits& l = robot.chain.joints[k].limits;
      q_target[k] = std::clamp(q_target[k] + small(rng), l.lower, l.upper);
    }
    const Iso3 X = forwardKinematics(robot.chain, q_target) * X_TC;
    const IkResult r =
        solver.solveAxisStep(X.translation(), X.linear() * axis_C, X_TC, axis_C, q, options);
    ASSERT_TRUE(r.ok) << "trial " << trial << ": " << q.transpose() << " -> "
                      << q_target.transpose() << ", errors " << r.position_error_m << " m, "
                      << r.rotation_error_rad << " rad";
    const Iso3 got = forwardKinematics(robot.chain, r.q) * X_TC;
    EXPECT_LE((got.translation() - X.translation()).norm(), options.tolerance);
    EXPECT_LE(std::acos(std::min(1.0, (got.linear() * axis_C).dot(X.linear() * axis_C))),
              2 * options.tolerance);
    EXPECT_LE((r.q - q).norm(),
              (q_target - q).norm() + std::sqrt(6.0) * options.limit_margin_step_rad + 1e-9)
        << "trial " << trial;
    EXPECT_LT((r.q - q).cwiseAbs().maxCoeff(), 0.5) << "trial " << trial;
  }
}

TEST(Ik, ChainsOtherThanSixJointsAreSolvedNumerically) {
  UrdfOptions o;
  o.tip_link = "right_link";
  const RobotModel one = loadUrdfRobot(std::string(PROPS_TEST_DATA) + "/two_arms.urdf", o);
  IkSolver solver(one.chain);
  EXPECT_FALSE(solver.hasNearPosition());
  EXPECT_FALSE(solver.configOf(Eigen::VectorXd::Zero(1)).has_value());
  Eigen::VectorXd q(1);
  q << 0.2;
  const Iso3 X = forwardKinematics(one.chain, q);
  const IkResult r = solver.solve(X, Eigen::VectorXd::Zero(1), IkOptions{});
  expectSolves(one.chain, X, r, 1e-9);
  EXPECT_NEAR(r.q[0], 0.2, 1e-9);
  EXPECT_THROW(solver.solve(X, Eigen::VectorXd::Zero(2), IkOptions{}), std::invalid_argument);
}

TEST(Ik, RequestedConfigurationIsHonoured) {
  const RobotModel robot = loadUrdfRobot(kIrb);
  IkSolver solver(robot.chain);
  Eigen::VectorXd q(6);
  q << 0.1, 0.4, 0.2, 0.5, 0.8, 0.3;
  const Iso3 X = forwardKinematics(robot.chain, q);
  // Of the eight branches of this pose only front-up-flip and front-up-noflip lie within the
  // IRB 2400's limits (its axis 3 allows -60..65 degrees).
  for (const std::string& name : allArmConfigNames()) {
    IkOptions options;
    options.config = parseArmConfig(name);
    options.max_restarts = 4;
    const IkResult r = solver.solve(X, midRange(robot.chain), options);
    const bool reachable = name == "front-up-flip" || name == "front-up-noflip";
    EXPECT_EQ(r.ok, reachable) << name;
    if (!r.ok) continue;
    EXPECT_EQ(solver.configOf(r.q)->name(), name);
    expectSolves(robot.chain, X, r, 1e-5);
  }
  EXPECT_FALSE(parseArmConfig("sideways").has_value());
}

TEST(Ik, PathModeFollowsAPathWithoutJumps) {
  const RobotModel robot = loadUrdfRobot(kNachi);
  IkSolver solver(robot.chain);
  Eigen::VectorXd q_a(6), delta(6);
  q_a << 0.2, 0.3, 0.4, -0.3, 0.05, 0.5;  // passes q5 = 0 (near the wrist singularity)
  delta << 0.002, -0.001, 0.0015, 0.0025, -0.0025, -0.002;
  Eigen::VectorXd previous = q_a, before;
  for (int i = 1; i <= 200; ++i) {
    const Eigen::VectorXd truth = q_a + i * delta;
    const Iso3 X = forwardKinematics(robot.chain, truth);
    const IkResult r = solver.solveStep(X, previous, IkOptions{}, i > 1 ? &before : nullptr);
    expectSolves(robot.chain, X, r, 1e-5);
    EXPECT_LE((r.q - previous).cwiseAbs().maxCoeff(), 2.0 * delta.cwiseAbs().maxCoeff()) << i;
    before = previous;
    previous = r.q;
  }
}

// Path mode on offset-wrist arms without a closed form (the UR5, and two test arms in its layout
// with 120 and 150 mm wrist offsets), the protocol of scripts/path-mode-segments.py: 20 straight
// joint-space segments of 200 steps (each joint within 0.9 of its range, clipped to +-pi, moving up
// to 0.5 rad), started from the segment's first joints. Every step solved, on the segment's own
// solution, no step over twice the segment's. Started by the single-pose solve instead (IkPath's
// last argument false), segments of each of the three arms land on another of the arm's solutions
// (up to pi away) and this test fails.
TEST(Ik, PathModeOnOffsetWristArms) {
  for (const std::string& file : {kUr5, std::string(PROPS_TEST_DATA) + "/offset_wrist_120.urdf",
                                  std::string(PROPS_TEST_DATA) + "/offset_wrist_150.urdf"}) {
    const RobotModel robot = loadUrdfRobot(file);
    const KinematicChain& c = robot.chain;
    IkSolver solver(c);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    double worst_ratio = 0.0, worst_off = 0.0;
    int failures = 0;
    for (int seg = 0; seg < 20; ++seg) {
      Eigen::VectorXd a(6), b(6);
      for (int k = 0; k < 6; ++k) {
        const double lo = std::max(c.joints[k].limits.lower, -M_PI);
        const double hi = std::min(c.joints[k].limits.upper, M_PI);
        a[k] = 0.9 * (lo + (hi - lo) * unit(rng));
        b[k] = std::clamp(a[k] + (unit(rng) - 0.5), 0.95 * lo, 0.95 * hi);
      }
      const double step = (b - a).cwiseAbs().maxCoeff() / 199.0;
      IkPath path(solver, a, IkOptions{}, true);
      Eigen::VectorXd previous;
      for (int i = 0; i < 200; ++i) {
        const Eigen::VectorXd truth = a + (b - a) * (i / 199.0);
        const IkResult r = path.next(forwardKinematics(c, truth));
        if (!r.ok) {
          ++failures;
          continue;
        }
        worst_off = std::max(worst_off, (r.q - truth).cwiseAbs().maxCoeff());
        if (previous.size()) {
          worst_ratio = std::max(worst_ratio, (r.q - previous).cwiseAbs().maxCoeff() / step);
        }
        previous = r.q;
      }
    }
    EXPECT_EQ(failures, 0) << file;
    EXPECT_LE(worst_ratio, 2.0) << file;
    EXPECT_LT(worst_off, 1e-4) << file;  // the segment's own solution, not another
  }
}

TEST(Ik, PathModeRefusesToSwitchBranches) {
  // A pose reachable only on another branch than the previous solution's: path mode reports it
  // (branch_change) and does not return the other branch's solution.
  const RobotModel robot = loadUrdfRobot(kNachi);
  IkSolver solver(robot.chain);
  std::mt19937_64 rng(9);
  const Eigen::VectorXd previous = (Eigen::VectorXd(6) << 0.0, 0.2, 0.3, 0.0, 0.6, 0.0).finished();
  const ArmConfig branch = *solver.configOf(previous);
  IkOptions on_branch;
  on_branch.config = branch;
  on_branch.max_restarts = 2;
  bool tested = false;
  for (int i = 0; i < 400 && !tested; ++i) {
    const Eigen::VectorXd q = randomConfig(robot.chain, rng);
    if (*solver.configOf(q) == branch) continue;
    const Iso3 X = forwardKinematics(robot.chain, q);
    if (solver.solve(X, previous, on_branch).ok) continue;  // reachable on the branch too
    const IkResult r = solver.solveStep(X, previous, IkOptions{});
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.status, IkStatus::kBranchChange);
    EXPECT_TRUE(r.q.isApprox(previous));
    tested = true;
  }
  EXPECT_TRUE(tested) << "no pose reachable only off the branch was found";
}

TEST(Ik, SameInputGivesBitIdenticalOutput) {
  const RobotModel robot = loadUrdfRobot(kUr5);
  IkSolver a(robot.chain), b(robot.chain);
  std::mt19937_64 rng(8);
  for (int i = 0; i < 50; ++i) {
    const Iso3 X = forwardKinematics(robot.chain, randomConfig(robot.chain, rng));
    const IkResult ra = a.solve(X, midRange(robot.chain), IkOptions{});
    const IkResult rb = b.solve(X, midRange(robot.chain), IkOptions{});
    const IkResult rc = a.solve(X, midRange(robot.chain), IkOptions{});
    EXPECT_EQ(ra.q, rb.q);
    EXPECT_EQ(ra.q, rc.q);
    EXPECT_EQ(ra.iterations, rb.iterations);
  }
}

// Arms no file describes: industrial topologies with random offsets, wrist shifts and axis
// signs, built straight in ZRP form. The near position is derived for each, not tuned to it.
TEST(Ik, RandomArmsNeverSeenBefore) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto sign = [&]() { return u(rng) < 0.0 ? -1.0 : 1.0; };
  for (int arm = 0; arm < 6; ++arm) {
    KinematicChain c;
    const double h = 0.3 + 0.3 * std::abs(u(rng)), a1 = 0.2 * std::abs(u(rng));
    const double l2 = 0.4 + 0.5 * std::abs(u(rng)), l3 = 0.4 + 0.5 * std::abs(u(rng));
    const double s5 = 0.05 * u(rng), s6 = 0.05 * u(rng), s6y = 0.05 * u(rng);
    const Vec3 b[6] = {{0, 0, 0},
                       {a1, 0.05 * u(rng), h},
                       {a1, 0, h + l2},
                       {a1, 0, h + l2 + 0.1},
                       {a1 + l3, 0, h + l2 + 0.1 + s5},
                       {a1 + l3 + 0.1, s6y, h + l2 + 0.1 + s5 + s6}};
    const Vec3 axis[6] = {Vec3::UnitZ(), Vec3::UnitY(), Vec3::UnitY(),
                          Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitX()};
    for (int k = 0; k < 6; ++k) {
      ZrpJoint j;
      j.name = "j" + std::to_string(k + 1);
      j.u_B = sign() * axis[k];
      j.b_B = b[k];
      j.limits = {true, -3.0, 3.0, 1.0, 1.0};
      c.joints.push_back(j);
    }
    c.X_BT0 = poseFromXyzRpy(b[5] + Vec3(0.1, 0.02, -0.01), Vec3(0.1, 1.5, 0.2));
    IkSolver solver(c);
    ASSERT_TRUE(solver.hasNearPosition());
    for (int i = 0; i < 150; ++i) {
      const Iso3 X = forwardKinematics(c, randomConfig(c, rng));
      expectSolves(c, X, solver.solve(X, Eigen::VectorXd::Zero(6), IkOptions{}), 1e-5);
    }
  }
}

TEST(Ik, AClosedFormAngleOutsideTheLimitsIsWrappedIntoThem) {
  // Joint 6 limited to [0, 6] rad: the closed form's -0.5 rad is outside, 2 pi - 0.5 inside,
  // though farther from the seed's 0.5. The start is wrapped into the limits, so the closed
  // form still solves the pose without an iteration.
  RobotModel robot = loadUrdfRobot(kIrb);
  robot.chain.joints[5].limits.bounded = true;
  robot.chain.joints[5].limits.lower = 0.0;
  robot.chain.joints[5].limits.upper = 6.0;
  IkSolver solver(robot.chain);
  Eigen::VectorXd q(6);
  q << 0.2, 0.3, -0.2, 0.7, 0.6, 2.0 * M_PI - 0.5;
  const Iso3 X = forwardKinematics(robot.chain, q);
  Eigen::VectorXd seed = midRange(robot.chain);
  seed[5] = 0.5;
  IkOptions options;
  options.config = solver.configOf(q);
  const IkResult r = solver.solve(X, seed, options);
  expectSolves(robot.chain, X, r, 1e-9);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_NEAR(r.q[5], 2.0 * M_PI - 0.5, 1e-9);
}

TEST(VirtualRobot, ASingularWristIsSolvedInClosedForm) {
  // With q5 = 0 (axes 4 and 6 in line) the wrist's two solutions meet; the closed form still
  // gives a configuration that reaches the pose.
  const RobotModel robot = loadUrdfRobot(kIrb);
  const VirtualRobot v(robot.chain);
  Eigen::VectorXd q(6);
  q << 0.2, 0.3, -0.2, 0.7, 0.0, -0.4;
  const Iso3 X = forwardKinematics(v.virtualChain(), q);
  std::vector<VirtualSolution> sols;
  v.solve(X, Vec3::Zero(), sols);
  // The singular branch itself (the arm's q1..q3, q5 = 0) must be among the solutions: the other
  // arm branches reach the pose too, so "some solution reaches it" alone would not notice.
  double best = std::numeric_limits<double>::infinity();
  for (const VirtualSolution& s : sols) {
    if ((s.q.head<3>() - q.head<3>()).norm() > 1e-9 || std::abs(s.q[4]) > 1e-6) continue;
    const Iso3 Y = forwardKinematics(v.virtualChain(), s.q);
    best = std::min(best, (Y.translation() - X.translation()).norm() +
                              rotationDistance(Y.linear(), X.linear()));
  }
  EXPECT_LT(best, 1e-6);
}

TEST(VirtualRobot, BranchNamesOfKnownPoses) {
  // The names are pinned: the sign of q5 decides the wrist's flip on the IRB 2400.
  const RobotModel robot = loadUrdfRobot(kIrb);
  const VirtualRobot v(robot.chain);
  Eigen::VectorXd q(6);
  q << 0.0, 0.3, 0.2, 0.0, 0.5, 0.0;
  EXPECT_EQ(v.configOf(q).name(), "front-up-noflip");
  q[4] = -0.5;
  EXPECT_EQ(v.configOf(q).name(), "front-up-flip");
}

}  // namespace
}  // namespace props
