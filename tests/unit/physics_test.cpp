// The physics twin (twin/physics): the Bullet multibody matches the robot model's kinematics, a
// static press on a flat plate gives stiffness x compression + preload, sliding passes stay in
// their force band, paths that dig in or lift off fail on the right passes, and two runs record
// bit-identical samples.

#include "twin/physics/simulate.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include <gtest/gtest.h>

#include "tests/unit/default_cell.h"
#include "tests/unit/physics_fixtures.h"
#include "twin/core/error.h"
#include "twin/scenario/scenario_loader.h"
#include "twin/urdf/urdf_loader.h"

namespace props {
namespace {

using Cell = DefaultCell;

const Cell& cell() {
  static const Cell c;
  return c;
}

TEST(Physics, MultibodyFollowsTheRobotModel) {
  // Bullet's link poses equal RobotModel::linkPoses in the world at several q (float precision).
  const Cell& c = cell();
  PhysicsCell world(c.robot, c.scenario.cell, TriangleMesh{});
  std::vector<Iso3> X_BL, X_WL;
  for (int trial = 0; trial < 4; ++trial) {
    Eigen::VectorXd q(6);
    q << 0.3 * trial, 0.2 - 0.1 * trial, -0.4 + 0.2 * trial, 0.7 * trial, -0.5 + 0.3 * trial,
        0.9 - 0.5 * trial;
    world.reset(q);
    c.robot.linkPoses(q, X_BL);
    world.linkPoses(X_WL);
    ASSERT_EQ(X_WL.size(), X_BL.size());
    for (std::size_t l = 0; l < X_BL.size(); ++l) {
      const Iso3 expected = c.scenario.cell.robot.X_WB * X_BL[l];
      EXPECT_LT((X_WL[l].translation() - expected.translation()).norm(), 2e-6) << l;
      EXPECT_LT(rotationDistance(X_WL[l].linear(), expected.linear()), 2e-6) << l;
    }
    // The tip's centre sits one radius behind the TCP on the axis, plus the compression.
    const Iso3 X_WC = c.scenario.cell.robot.X_WB * forwardKinematics(c.robot.chain, q) *
                      c.scenario.cell.tool.X_FT * c.scenario.cell.tool.X_TC;
    const Vec3 axis_W = X_WC.linear() * c.scenario.cell.tool.compliance.axis_T;
    const double r = c.scenario.cell.tool.tip_radius_m;
    EXPECT_LT((world.tipCentre() - (X_WC.translation() - r * axis_W)).norm(), 2e-6);
    world.setCompression(0.004);
    EXPECT_LT((world.tipCentre() - (X_WC.translation() - (r + 0.004) * axis_W)).norm(), 2e-6);
  }
}

TEST(Physics, StaticPressOnAFlatPlateMatchesTheSpringModel) {
  // Pressed straight down at a known compression, the contact force equals k x + preload within
  // 0.1 %, and the compression is the commanded one.
  const Cell& c = cell();
  const Plate plate = flatPlate();
  for (const double depth : {0.002, 0.005, 0.008}) {
    PhysicsCell world(c.robot, c.scenario.cell, plate.mesh_W);
    const Eigen::VectorXd q =
        pressPose(c.robot, c.scenario.cell, plate.centre_W - depth * Vec3::UnitZ());
    world.reset(q);
    // The slide starts at the press's compression: a triangle mesh has no inside, so a tip whose
    // centre starts below the surface (depth > radius) would be pushed through it.
    world.setCompression(depth);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
    PhysicsState state;
    for (int i = 0; i < 1500; ++i) world.step(q, zero);
    world.read(state);
    const Compliance& k = c.scenario.cell.tool.compliance;
    const double force = state.f_W_die.dot(state.axis_W);
    const double model = k.stiffness_n_per_m * state.compression_m + k.preload_n;
    const double nominal = k.stiffness_n_per_m * depth + k.preload_n;
    EXPECT_LT(std::abs(force - model), 1e-3 * model) << depth;
    EXPECT_LT(std::abs(force - nominal), 1e-3 * nominal) << depth;
    EXPECT_GT(state.contacts, 0);
    EXPECT_NEAR(state.compression_m, depth, 1e-5);
  }
}

TEST(Physics, SlidingPassesStayInTheirBand) {
  // Three raster passes over the plate at 30 mm/s and 1 kHz: in band, in contact, and the spring
  // model within 1 % of the target.
  const Cell& c = cell();
  const Plate plate = flatPlate();
  SimulationOptions o;
  o.band = {20.0, 5.0};
  const RunRecord rec =
      simulateRun(c.robot, c.scenario.cell, plate.mesh_W, {raster(plate, 3, {0, 0, 0})}, o);
  ASSERT_TRUE(rec.ok) << rec.failure;
  const RunValidation& v = rec.validation;
  EXPECT_TRUE(v.validated);
  ASSERT_EQ(v.passes.size(), 3u);
  EXPECT_EQ(v.stats.contact_loss, 0);
  EXPECT_GE(v.stats.in_band_fraction(), 0.99);
  EXPECT_LE(v.stats.spring_rms_err_n, 0.01 * o.band.target_n);
  EXPECT_NEAR(v.stats.mean_n, 20.0, 0.2);
  EXPECT_TRUE(v.failed.empty());
  EXPECT_LT(v.max_tcp_error_m, 1e-4);
}

TEST(Physics, DigInAndLiftOffFailTheirPasses) {
  // Pass 1 is commanded 10 mm into the plate (compression past the 12 mm stroke), pass 2 10 mm
  // above it: the run fails on those two passes, with the reasons, and pass 0 passes.
  const Cell& c = cell();
  const Plate plate = flatPlate();
  SimulationOptions o;
  const RunRecord rec = simulateRun(c.robot, c.scenario.cell, plate.mesh_W,
                                    {raster(plate, 3, {0, -0.010, 0.010})}, o);
  ASSERT_TRUE(rec.ok) << rec.failure;
  const RunValidation& v = rec.validation;
  EXPECT_FALSE(v.validated);
  ASSERT_EQ(v.passes.size(), 3u);
  EXPECT_TRUE(v.passes[0].ok);
  EXPECT_FALSE(v.passes[1].ok);
  EXPECT_TRUE(v.passes[1].stroke_hit);
  EXPECT_FALSE(v.passes[2].ok);
  EXPECT_EQ(v.passes[2].stats.contact_loss, v.passes[2].stats.samples);
  bool stroke = false, lost = false;
  for (const FailedSegment& f : v.failed) {
    EXPECT_NE(f.pass, 0) << f.reason;
    stroke |= f.pass == 1 && f.reason == "stroke limit";
    lost |= f.pass == 2 && f.reason == "contact loss";
  }
  EXPECT_TRUE(stroke);
  EXPECT_TRUE(lost);
}

TEST(ContactSurface, FindsTheExactFootOnAPlateAndACrown) {
  // The foot of points above the plate and above a 20 mm crown (z = b (1 - (y/h)^2)): on the
  // surface, the offset along its normal, the normal the patch's own (checked against a dense
  // search), a point beyond reach not found, and the warm start reused along a line.
  for (const double bump : {0.0, 0.02}) {
    const Plate plate = flatPlate(Vec3(1.2, 0.0, 0.80), 0.3, 12, bump);
    auto surface = plateSurface(plate, 0.3, bump);
    const PlatePatch patch(plate.centre_W - bump * Vec3::UnitZ(), 0.3, bump);
    for (int i = 0; i < 40; ++i) {
      const double x = -0.1 + 0.0007 * i, y = -0.12 + 0.0006 * i, up = 0.004 + 0.0001 * i;
      Vec3 p0, n0;
      patch.pointNormal(x, y, p0, n0);
      const Vec3 q = p0 + up * n0;
      SurfaceFoot foot;
      ASSERT_TRUE(surface->closest(q, 0.01, foot)) << i;
      EXPECT_LT((foot.p_W - p0).norm(), 1e-9) << i;
      EXPECT_LT((foot.n_W - n0).norm(), 1e-9) << i;
      EXPECT_NEAR(foot.distance_m, up, 1e-9) << i;
      // Nothing nearer on a 0.5 mm grid around it.
      double nearest = 1e9;
      for (double du = -0.01; du <= 0.01; du += 0.0005)
        for (double dv = -0.01; dv <= 0.01; dv += 0.0005)
          nearest = std::min(nearest, (patch.point(x + du, y + dv) - q).norm());
      EXPECT_LE(foot.distance_m, nearest + 1e-12) << i;
    }
    SurfaceFoot foot;
    EXPECT_FALSE(surface->closest(plate.centre_W + Vec3(0, 0, 0.05), 0.01, foot));
    EXPECT_GT(surface->stats().found, 0);
    EXPECT_LT(surface->stats().cold_starts, 10);  // warm starts along the line
  }
}

TEST(ContactSurface, ABumpRaisesTheSurfaceByItsHeightAtItsCentre) {
  const Plate plate = flatPlate();
  auto surface = plateSurface(plate);
  surface->setBump({plate.centre_W, 0.003, 0.01});
  SurfaceFoot foot;
  ASSERT_TRUE(surface->closest(plate.centre_W + Vec3(0, 0, 0.008), 0.01, foot));
  EXPECT_NEAR(foot.distance_m, 0.005, 1e-9);
  EXPECT_NEAR(foot.p_W.z(), plate.centre_W.z() + 0.003, 1e-9);
  // Half way out, half the height and the normal tilted outwards; beyond the radius, none.
  ASSERT_TRUE(surface->closest(plate.centre_W + Vec3(0.005, 0, 0.008), 0.01, foot));
  EXPECT_NEAR(foot.p_W.z(), plate.centre_W.z() + 0.0015, 1e-9);
  EXPECT_GT(foot.n_W.x(), 0.1);
  ASSERT_TRUE(surface->closest(plate.centre_W + Vec3(0.02, 0, 0.008), 0.01, foot));
  EXPECT_NEAR(foot.p_W.z(), plate.centre_W.z(), 1e-12);
}

TEST(Physics, TheBallMeetsTheExactSurfaceNotTheFacets) {
  // The crowned plate meshed coarsely (25 mm squares: facets up to 1.5 degrees off the crown):
  // against the mesh the force along the axis wanders with the facets; against the exact
  // surface it holds the spring model within 0.5 % RMS, every substep carried by the exact foot.
  const Cell& c = cell();
  const Plate plate = flatPlate(Vec3(1.2, 0.0, 0.80), 0.3, 12, 0.02);
  auto surface = plateSurface(plate, 0.3, 0.02);
  SimulationOptions o;
  o.band = {20.0, 5.0, 0.02};
  ToolPath path = raster(plate, 2, {0, 0});
  // The raster's points follow the crown (its passes are at y = +-2.5 mm, the crown's top).
  for (ToolPathPoint& p : path.points) {
    const double v = p.p_P.y() - plate.centre_W.y();
    p.p_P.z() += 0.02 * (1 - (v / 0.15) * (v / 0.15)) - 0.02;
  }
  o.exact_surface = surface.get();
  const RunRecord exact = simulateRun(c.robot, c.scenario.cell, plate.mesh_W, {path}, o);
  ASSERT_TRUE(exact.ok) << exact.failure;
  EXPECT_EQ(exact.contact_model, "exact surface");
  EXPECT_TRUE(exact.validation.validated);
  EXPECT_GT(exact.exact_contact_substeps, 0);
  EXPECT_EQ(exact.mesh_contact_substeps, 0);
  EXPECT_LE(exact.validation.stats.spring_rms_err_n, 0.005 * 20.0);
  EXPECT_EQ(exact.validation.stats.contact_loss, 0);
  o.exact_surface = nullptr;
  const RunRecord mesh = simulateRun(c.robot, c.scenario.cell, plate.mesh_W, {path}, o);
  ASSERT_TRUE(mesh.ok) << mesh.failure;
  EXPECT_EQ(mesh.contact_model, "mesh");
  EXPECT_GT(mesh.validation.stats.max_err_n, exact.validation.stats.max_err_n);
  std::printf("crowned plate, 25 mm facets: max force error %.3f N on the mesh, %.3f N exact\n",
              mesh.validation.stats.max_err_n, exact.validation.stats.max_err_n);
}

TEST(Physics, FaultsInTheSimulatedWorldFailExactlyWhenTheForceLeavesItsBand) {
  // The compliant tool absorbs what is under tolerance / stiffness (5 N / 2,000 N/m = 2.5 mm):
  // the plate 3 mm higher than planned, or a 3 mm bump under pass 1, fails with the pass named;
  // 1 mm of either validates, the force moved by about 2 N; none validates.
  const Cell& c = cell();
  const Plate plate = flatPlate();
  const ToolPath path = raster(plate, 3, {0, 0, 0});
  SimulationOptions o;
  o.band = {20.0, 5.0, 0.02};
  auto run = [&](double raise_m, double bump_m) {
    auto surface = plateSurface(plate, 0.3, 0.0, Iso3(Eigen::Translation3d(0, 0, raise_m)));
    if (bump_m != 0.0) surface->setBump({plate.centre_W, bump_m, 0.01});
    SimulationOptions so = o;
    so.exact_surface = surface.get();
    const Plate moved = flatPlate(plate.centre_W + Vec3(0, 0, raise_m));
    return simulateRun(c.robot, c.scenario.cell, moved.mesh_W, {path}, so);
  };
  const RunRecord none = run(0.0, 0.0);
  EXPECT_TRUE(none.validation.validated);
  const RunRecord high3 = run(0.003, 0.0);
  EXPECT_FALSE(high3.validation.validated);
  ASSERT_FALSE(high3.validation.failed.empty());
  EXPECT_EQ(high3.validation.failed[0].reason, "above band");
  EXPECT_NEAR(high3.validation.stats.mean_n, 26.0, 0.5);
  const RunRecord high1 = run(0.001, 0.0);
  EXPECT_TRUE(high1.validation.validated);
  EXPECT_NEAR(high1.validation.stats.mean_n, 22.0, 0.3);
  // The bump sits under pass 1 (y = 0), at the passes' middle.
  const RunRecord bump3 = run(0.0, 0.003);
  EXPECT_FALSE(bump3.validation.validated);
  ASSERT_FALSE(bump3.validation.failed.empty());
  for (const FailedSegment& f : bump3.validation.failed) {
    EXPECT_EQ(f.pass, 1) << f.reason;
    EXPECT_EQ(f.reason, "above band");
    EXPECT_NEAR(f.first_point, 0.5 * static_cast<double>(path.points.size()), 8);
    EXPECT_GT(f.worst_force_n, 25.0);
  }
  const RunRecord bump1 = run(0.0, 0.001);
  EXPECT_TRUE(bump1.validation.validated);
  EXPECT_GT(bump1.validation.stats.max_err_n, 1.5);
  EXPECT_LT(bump1.validation.stats.max_err_n, 3.0);
}

TEST(Physics, FeedforwardCarriesTheArmSoTheServosDoNot) {
  // Held still, the inverse dynamics is gravity's torque: fed forward, the servos carry (almost)
  // nothing; without it, Bullet's servos carry it all and their torques equal it (the
  // recursive Newton-Euler agrees with Bullet's own dynamics of the same bodies). Moving, the
  // torque grows linearly with the acceleration (M(q) qdd).
  const Cell& c = cell();
  Eigen::VectorXd q(6);
  q << 0.2, 0.4, -0.3, 0.5, 0.6, -0.4;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  PhysicsOptions on, off;
  off.feedforward = false;
  PhysicsCell held(c.robot, c.scenario.cell, TriangleMesh{}, on),
      bare(c.robot, c.scenario.cell, TriangleMesh{}, off);
  const Eigen::VectorXd g = held.inverseDynamics(q, zero, zero);
  // The torque of gravity on the shoulder and elbow is large, on the wrist's roll small.
  EXPECT_GT(std::abs(g[1]), 50.0);
  EXPECT_GT(std::abs(g[2]), 20.0);
  held.reset(q);
  bare.reset(q);
  for (int i = 0; i < 500; ++i) {
    held.step(q, zero, zero);
    bare.step(q, zero, zero);
  }
  const Eigen::VectorXd servo_on = held.servoTorques(), servo_off = bare.servoTorques();
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(std::abs(servo_on[k]), 0.02 * std::abs(g[k]) + 0.5) << k;
    EXPECT_NEAR(servo_off[k], g[k], 0.05 * std::abs(g[k]) + 0.5) << k;
  }
  Eigen::VectorXd qdd(6);
  qdd << 1.0, -0.5, 0.8, 0.0, 0.3, 2.0;
  const Eigen::VectorXd moving = held.inverseDynamics(q, zero, qdd);
  EXPECT_GT((moving - g).norm(), 1.0);  // inertia: M(q) qdd
  const Eigen::VectorXd twice = held.inverseDynamics(q, zero, 2.0 * qdd);
  EXPECT_LT(((twice - g) - 2.0 * (moving - g)).norm(), 1e-9 * (1.0 + twice.norm()));
}

TEST(Physics, AnArmThatDoesNotFollowItsCommandFailsOnTracking) {
  // The same passes with the arm's efforts cut to a hundredth: it sags under its own weight,
  // the TCP leaves its command by more than 1 mm, and the gate names "tracking" and the joint.
  const Cell& c = cell();
  const Plate plate = flatPlate();
  RobotModel weak = c.robot;
  for (ZrpJoint& j : weak.chain.joints) j.limits.effort *= 0.01;
  SimulationOptions o;
  o.band = {20.0, 5.0, 0.02};
  const RunRecord rec =
      simulateRun(weak, c.scenario.cell, plate.mesh_W, {raster(plate, 1, {0})}, o);
  ASSERT_TRUE(rec.ok) << rec.failure;
  EXPECT_FALSE(rec.validation.validated);
  ASSERT_FALSE(rec.validation.failed.empty());
  EXPECT_EQ(rec.validation.failed[0].reason, "tracking");
  EXPECT_NE(rec.validation.failed[0].detail.find("joint"), std::string::npos);
  EXPECT_GT(rec.validation.max_tcp_error_m, 1e-3);
  ASSERT_EQ(rec.joint_tracking_max_rad.size(), 6u);
  // And the strong arm tracks: every joint within 1e-3 rad.
  const RunRecord ok =
      simulateRun(c.robot, c.scenario.cell, plate.mesh_W, {raster(plate, 1, {0})}, o);
  for (double e : ok.joint_tracking_max_rad) EXPECT_LT(e, 1e-3);
}

TEST(Physics, APathOutOfReachIsLeftOutAndFailsTheGate) {
  // Three paths, the middle one 3 m away: it is not simulated, it is named as unreachable, and
  // the other two are run and pass.
  const Cell& c = cell();
  const Plate plate = flatPlate();
  ToolPath far = raster(plate, 1, {0});
  for (ToolPathPoint& p : far.points) p.p_P += Vec3(3.0, 0, 0);
  SimulationOptions o;
  const RunRecord rec = simulateRun(c.robot, c.scenario.cell, plate.mesh_W,
                                    {raster(plate, 1, {0}), far, raster(plate, 1, {0})}, o);
  ASSERT_TRUE(rec.ok) << rec.failure;
  EXPECT_EQ(rec.skipped_paths, 1);
  const RunValidation& v = rec.validation;
  EXPECT_FALSE(v.validated);
  ASSERT_EQ(v.passes.size(), 2u);
  EXPECT_TRUE(v.passes[0].ok && v.passes[1].ok);
  EXPECT_EQ(v.passes[1].path, 2);
  ASSERT_EQ(v.failed.size(), 1u);
  EXPECT_EQ(v.failed[0].reason, "unreachable");
  EXPECT_EQ(v.failed[0].path, 1);
  EXPECT_EQ(v.failed[0].first_point, static_cast<int>(far.points.size()));
}

TEST(Trajectory, BetweenPathsTheToolRisesAndJointAccelerationsStayLimited) {
  // Two raster paths on the plate: between them the TCP rises link_lift_m above the higher end
  // before the joint-space move, and from knot to knot no joint's speed changes by more than its
  // acceleration limit allows (speed limit x fraction reached in accel_time_s).
  const Cell& c = cell();
  const Plate plate = flatPlate();
  ToolPath second = raster(plate, 1, {0});
  for (ToolPathPoint& p : second.points) p.p_P += Vec3(0, 0.08, 0);
  TrajectoryOptions o;
  o.press_depth_m = 0.005;
  const Trajectory t = buildTrajectory(c.robot, c.scenario.cell, {raster(plate, 1, {0}), second},
                                       midRange(c.robot.chain), o);
  ASSERT_TRUE(t.ok) << t.failure;
  ASSERT_TRUE(t.skipped.empty());
  double top = -1.0, ends = -1.0;
  for (std::size_t i = 1; i < t.knots.size(); ++i) {
    const TrajectoryKnot& k = t.knots[i];
    if (k.path == 1 && k.point == 0) top = std::max(top, k.X_WC.translation().z());
    if (k.path == 0) ends = std::max(ends, k.X_WC.translation().z());
  }
  EXPECT_GE(top, ends + o.link_lift_m - 1e-9);
  const int n = c.robot.chain.dof();
  auto speed = [&](std::size_t i, int j) {
    const double T = t.knots[i].t_s - t.knots[i - 1].t_s;
    return t.knots[i].eased || T <= 0 ? 0.0 : (t.knots[i].q[j] - t.knots[i - 1].q[j]) / T;
  };
  double worst = 0.0;
  for (std::size_t i = 2; i < t.knots.size(); ++i) {
    if (t.knots[i].eased || t.knots[i - 1].eased) continue;
    const double span = 0.5 * (t.knots[i].t_s - t.knots[i - 2].t_s);
    for (int j = 0; j < n; ++j) {
      const double a =
          c.robot.chain.joints[j].limits.velocity * o.joint_speed_fraction / o.accel_time_s;
      worst = std::max(worst, std::abs(speed(i, j) - speed(i - 1, j)) / (a * span));
    }
  }
  EXPECT_LE(worst, 1.0 + 1e-9);
}

TEST(Trajectory, ALeaningBallTouchesWhereItsCentreStandsAlongTheNormal) {
  // A raster on the plate with the axis leaning 20 degrees: each polish knot's TCP is the ball's
  // front point on the axis, r from a centre r above the contact point, pressed press_depth_m
  // along the axis, so the ball touches the plate at the path point whichever way it leans.
  const Cell& c = cell();
  const Plate plate = flatPlate();
  ToolPath path = raster(plate, 1, {0});
  const double lean = 20.0 * M_PI / 180.0;
  const Vec3 axis(std::sin(lean), 0.0, -std::cos(lean));
  for (ToolPathPoint& p : path.points) p.axis_P = axis;
  TrajectoryOptions o;
  o.press_depth_m = 0.005;
  const Trajectory t =
      buildTrajectory(c.robot, c.scenario.cell, {path}, midRange(c.robot.chain), o);
  ASSERT_TRUE(t.ok) << t.failure;
  const double r = c.scenario.cell.tool.tip_radius_m;
  int checked = 0;
  for (const TrajectoryKnot& k : t.knots) {
    if (k.kind != MoveKind::kPolish || k.point < 2) continue;
    const ToolPathPoint& p = path.points[k.point];
    if (p.kind != MoveKind::kPolish) continue;
    const Vec3 ahead = path.points[k.point].p_P - path.points[k.point - 1].p_P;
    // Knots between two points lie on the straight line between their TCPs (to the IK's
    // tolerance: with the roll free the knot records the pose the arm reached).
    const Vec3 expect = p.p_P + r * p.n_P + (r + o.press_depth_m) * axis;
    const Vec3 off = k.X_WC.translation() - expect;
    EXPECT_LT((off - off.dot(ahead.normalized()) * ahead.normalized()).norm(), o.ik.tolerance);
    EXPECT_LT(std::acos(std::min(1.0, (k.X_WC.linear() * Vec3::UnitZ()).dot(axis))), 1e-4);
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

TEST(Physics, TwoRunsRecordBitIdenticalSamples) {
  // Against the mesh and against the exact surface (each run with a surface of its own: the
  // warm starts are state), two runs of the same paths record the same bits.
  const Cell& c = cell();
  const Plate plate = flatPlate();
  const std::vector<ToolPath> paths = {raster(plate, 2, {0, 0})};
  for (const bool exact : {false, true}) {
    auto run = [&] {
      SimulationOptions o;
      auto surface = plateSurface(plate);
      if (exact) o.exact_surface = surface.get();
      return simulateRun(c.robot, c.scenario.cell, plate.mesh_W, paths, o);
    };
    const RunRecord a = run(), b = run();
    ASSERT_TRUE(a.ok && b.ok);
    EXPECT_EQ(a.contact_model, exact ? "exact surface" : "mesh");
    ASSERT_EQ(a.samples.size(), b.samples.size());
    int differing = 0;
    for (std::size_t i = 0; i < a.samples.size(); ++i) {
      const RunSample &x = a.samples[i], &y = b.samples[i];
      const double ax[] = {x.t_s,      x.force_n,  x.lateral_force_n, x.compression_m,  x.p_WC.x(),
                           x.p_WC.y(), x.p_WC.z(), x.p_W_contact.x(), x.joint_error_rad};
      const double bx[] = {y.t_s,      y.force_n,  y.lateral_force_n, y.compression_m,  y.p_WC.x(),
                           y.p_WC.y(), y.p_WC.z(), y.p_W_contact.x(), y.joint_error_rad};
      differing += std::memcmp(ax, bx, sizeof ax) != 0 || x.contacts != y.contacts;
    }
    EXPECT_EQ(differing, 0) << exact;
  }
}

TEST(Physics, BadComplianceIsAnInputError) {
  const Cell& c = cell();
  Workcell w = c.scenario.cell;
  w.tool.compliance.stiffness_n_per_m = 0.0;
  try {
    PhysicsCell world(c.robot, w, TriangleMesh{});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "tool 'compliant_spindle' compliance: expected a positive stiffness");
  }
}

}  // namespace
}  // namespace props
