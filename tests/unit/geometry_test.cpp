// Rotations and line distances in twin/core/geometry.h.

#include "twin/core/geometry.h"

#include <cmath>

#include <gtest/gtest.h>

namespace props {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Geometry, RpyIsFixedAxesXThenYThenZ) {
  // URDF: R = Rz(y) Ry(p) Rx(r).
  const Vec3 rpy(0.3, -0.7, 1.9);
  const Mat3 expected =
      (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
       Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
          .toRotationMatrix();
  EXPECT_LT((rotationFromRpy(rpy) - expected).norm(), 1e-15);
}

TEST(Geometry, RotationAboutMatchesAngleAxis) {
  const Vec3 u = Vec3(1, -2, 0.5).normalized();
  for (double a : {-3.0, -0.1, 0.0, 1e-9, 2.5}) {
    EXPECT_LT((rotationAbout(u, a) - Eigen::AngleAxisd(a, u).toRotationMatrix()).norm(), 1e-15);
  }
}

TEST(Geometry, RotationDistanceIsTheAngle) {
  const Mat3 R = rotationFromRpy(Vec3(0.1, 0.2, 0.3));
  const Vec3 u = Vec3(0.3, 0.4, -0.2).normalized();
  for (double a : {1e-12, 1e-6, 0.5, 3.0, kPi - 1e-9}) {
    EXPECT_NEAR(rotationDistance(R, R * rotationAbout(u, a)), a, 1e-12) << a;
  }
}

TEST(Geometry, CanonicalQuaternionHasNonNegativeW) {
  const Mat3 R = rotationAbout(Vec3::UnitZ(), 3.0);
  const Quat q = canonicalQuaternion(R);
  EXPECT_GE(q.w(), 0.0);
  EXPECT_NEAR(q.norm(), 1.0, 1e-15);
  EXPECT_LT((q.toRotationMatrix() - R).norm(), 1e-15);
}

TEST(Geometry, LineDistanceSkewParallelAndIntersecting) {
  // Skew: x axis and a y-direction line 0.035 above it.
  EXPECT_NEAR(lineDistance(Vec3::UnitX(), Vec3::Zero(), Vec3::UnitY(), Vec3(2, 0, 0.035)), 0.035,
              1e-15);
  // Parallel, offset by (0, 0.025, 0.055).
  EXPECT_NEAR(lineDistance(Vec3::UnitX(), Vec3::Zero(), Vec3::UnitX(), Vec3(5, 0.025, 0.055)),
              std::hypot(0.025, 0.055), 1e-15);
  // Intersecting.
  EXPECT_NEAR(lineDistance(Vec3::UnitX(), Vec3(1, 1, 1), Vec3::UnitZ(), Vec3(3, 1, -4)), 0.0,
              1e-15);
}

}  // namespace
}  // namespace props
