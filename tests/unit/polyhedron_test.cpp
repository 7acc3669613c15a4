// Convex polyhedra in half-space form and the primitives that make them.

#include <cmath>

#include <gtest/gtest.h>

#include "twin/core/primitives.h"

namespace props {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Polyhedron, BoxHasSixUnitPlanesAndItsVolume) {
  const ConvexPolyhedron box = makeBox(Vec3(0.2, 0.4, 0.6));
  ASSERT_EQ(box.planes().size(), 6u);
  ASSERT_EQ(box.vertices().size(), 8u);
  for (const Plane& p : box.planes()) {
    EXPECT_NEAR(p.n.norm(), 1.0, 1e-15);
    // Each plane is a face: its offset is the half size along its normal.
    const double half = std::abs(p.n.dot(Vec3(0.1, 0.2, 0.3)));
    EXPECT_NEAR(p.d, half, 1e-15);
  }
  EXPECT_NEAR(box.volume(), 0.2 * 0.4 * 0.6, 1e-15);
  EXPECT_LT(box.centroid().norm(), 1e-15);
}

TEST(Polyhedron, ContainsWithMarginGrowsThePlanes) {
  const ConvexPolyhedron box = makeBox(Vec3(1, 1, 1));
  EXPECT_TRUE(box.contains(Vec3(0.49, -0.49, 0.0)));
  EXPECT_FALSE(box.contains(Vec3(0.51, 0.0, 0.0)));
  // Eq. 4-5: d' = d + eps_d.
  EXPECT_TRUE(box.contains(Vec3(0.51, 0.0, 0.0), 0.02));
  EXPECT_FALSE(box.contains(Vec3(0.53, 0.0, 0.0), 0.02));
}

TEST(Polyhedron, TransformedMovesPlanesVerticesAndCentroid) {
  const Iso3 X = poseFromXyzRpy(Vec3(1, 2, 3), Vec3(0.3, 0.2, 0.1));
  const ConvexPolyhedron box = makeBox(Vec3(0.2, 0.3, 0.4));
  const ConvexPolyhedron moved = box.transformed(X);
  EXPECT_LT((moved.centroid() - X.translation()).norm(), 1e-15);
  for (const Vec3& v : moved.vertices()) {
    for (const Plane& p : moved.planes()) EXPECT_LE(p.n.dot(v), p.d + 1e-12);
  }
  EXPECT_TRUE(moved.contains(X * Vec3(0.09, 0.14, 0.19)));
  EXPECT_FALSE(moved.contains(X * Vec3(0.11, 0.0, 0.0)));
}

TEST(Polyhedron, PyramidApexAndFrustum) {
  const ConvexPolyhedron apex = makePyramid(0.4, 0.2, 0.3);
  EXPECT_EQ(apex.planes().size(), 5u);
  EXPECT_NEAR(apex.volume(), 0.4 * 0.2 * 0.3 / 3.0, 1e-15);
  EXPECT_NEAR(apex.centroid().z(), 0.3 / 4.0, 1e-15);  // a pyramid's centroid is h/4 up
  const ConvexPolyhedron frustum = makePyramid(0.4, 0.4, 0.3, 0.2, 0.2);
  EXPECT_EQ(frustum.planes().size(), 6u);
  // V = h/3 (A1 + A2 + sqrt(A1 A2)).
  EXPECT_NEAR(frustum.volume(), 0.3 / 3.0 * (0.16 + 0.04 + 0.08), 1e-15);
  EXPECT_THROW(makePyramid(0.4, 0.4, 0.3, 0.2, 0.0), std::invalid_argument);
}

TEST(Polyhedron, CylinderIsCircumscribedWithinTolerance) {
  const double r = 0.05, tol = 1e-4;
  const ConvexPolyhedron c = makeCylinder(r, 0.2, tol);
  for (const Plane& p : c.planes()) {
    if (std::abs(p.n.z()) < 0.5) {
      EXPECT_NEAR(p.d, r, 1e-12);  // sides touch the true cylinder
    }
  }
  double farthest = 0.0;
  for (const Vec3& v : c.vertices()) farthest = std::max(farthest, std::hypot(v.x(), v.y()));
  EXPECT_GT(farthest, r);
  EXPECT_LE(farthest - r, tol + 1e-15);
  EXPECT_GT(c.volume(), kPi * r * r * 0.2);
}

TEST(Polyhedron, ACylinderToleranceTooFineIsRefusedNotMillionsOfSides) {
  // 1e-15 m on a 5 cm radius would take 1.5e7 sides; 1e-17 m rounds r / (r + tol) to 1 (no
  // angle at all). Both are refused with the finest tolerance allowed; that one still works.
  for (double tol : {1e-15, 1e-17, 0.0 + 1e-300}) {
    try {
      makeCylinder(0.05, 0.1, tol);
      ADD_FAILURE() << tol << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("is too fine for radius 0.05 m"), std::string::npos)
          << e.what();
    }
  }
  const double finest = 0.05 / std::cos(kPi / 1024) - 0.05;
  EXPECT_LE(makeCylinder(0.05, 0.1, 1.01 * finest).planes().size(), 1024u + 2u);
}

TEST(Polyhedron, SphereIsCircumscribedWithinTolerance) {
  const double r = 0.04, tol = 5e-4;
  const ConvexPolyhedron s = makeSphere(r, tol);
  for (const Plane& p : s.planes()) EXPECT_GE(p.d, r - 1e-12);  // contains the sphere
  double farthest = 0.0;
  for (const Vec3& v : s.vertices()) farthest = std::max(farthest, v.norm());
  EXPECT_LE(farthest - r, tol + 1e-12);
  EXPECT_GT(s.volume(), 4.0 / 3.0 * kPi * r * r * r);
}

TEST(Polyhedron, NonConvexFacesAreRejected) {
  // A box with one vertex pushed inward: its faces are no longer a convex solid.
  ConvexPolyhedron box = makeBox(Vec3(1, 1, 1));
  std::vector<Vec3> v = box.vertices();
  v[6] *= 0.5;
  const std::vector<std::vector<int>> faces = {{3, 2, 1, 0}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                               {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  EXPECT_THROW(ConvexPolyhedron::fromFaces(v, faces), std::invalid_argument);
}

TEST(Polyhedron, UnionCountsPlanes) {
  ConvexUnion u;
  u.pieces.push_back(makeBox(Vec3(1, 1, 1)));
  u.pieces.push_back(makePyramid(1, 1, 1));
  EXPECT_EQ(u.planeCount(), 11u);
  EXPECT_EQ(u.transformed(Iso3::Identity()).pieces.size(), 2u);
}

}  // namespace
}  // namespace props

namespace props {
namespace {

// Building a polyhedron from its planes is quadratic in them: a 50,000-plane polyhedron (which
// did not finish) is refused at once; the limit itself builds.
TEST(Polyhedron, TooManyPlanesAreRefused) {
  auto sphereish = [](int n) {
    std::vector<Plane> planes;
    for (int i = 0; i < n; ++i) {
      const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z);
      const double a = 2.399963229728653 * i;  // golden angle
      planes.push_back({Vec3(r * std::cos(a), r * std::sin(a), z), 1.0});
    }
    return planes;
  };
  try {
    ConvexPolyhedron::fromPlanes(sphereish(50000));
    ADD_FAILURE() << "built";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("50000 planes; the limit is 4096"), std::string::npos);
  }
  EXPECT_EQ(ConvexPolyhedron::fromPlanes(sphereish(200)).planes().size(), 200u);
}

}  // namespace
}  // namespace props
