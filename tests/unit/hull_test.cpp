// Convex hulls and decomposition of meshes (twin/hull, on Bullet's hull computer and HACD).

#include "twin/hull/convex_hull.h"

#include <random>

#include <gtest/gtest.h>

namespace props {
namespace {

TEST(Hull, CubeCornersWithInteriorPointsGiveTheCube) {
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i)
    pts.emplace_back(i & 1 ? 0.3 : -0.3, i & 2 ? 0.2 : -0.2, i & 4 ? 0.1 : -0.1);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.09, 0.09);
  for (int i = 0; i < 200; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  const ConvexPolyhedron h = convexHull(pts);
  EXPECT_EQ(h.vertices().size(), 8u);
  EXPECT_EQ(h.planes().size(), 6u);
  EXPECT_NEAR(h.volume(), 0.6 * 0.4 * 0.2, 1e-12);
  for (const Plane& p : h.planes()) EXPECT_LT(p.d - std::abs(p.n.dot(Vec3(0.3, 0.2, 0.1))), 1e-9);
}

TEST(Hull, RandomCloudIsContainedAndVerticesAreInputPoints) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 0.1);
  std::vector<Vec3> pts;
  for (int i = 0; i < 2000; ++i) pts.emplace_back(n(rng), 2.0 * n(rng), 0.5 * n(rng));
  const ConvexPolyhedron h = convexHull(pts);
  for (const Vec3& p : pts) EXPECT_TRUE(h.contains(p, 1e-12));
  for (const Vec3& v : h.vertices()) {
    EXPECT_TRUE(std::find(pts.begin(), pts.end(), v) != pts.end());
  }
  // The planes hug the points: each supports at least one vertex.
  for (const Plane& p : h.planes()) {
    double best = -1e9;
    for (const Vec3& v : h.vertices()) best = std::max(best, p.n.dot(v));
    EXPECT_NEAR(best, p.d, 1e-12);
  }
}

TEST(Hull, RealCollisionMeshesAreHuggedWithinBulletsRounding) {
  // Bullet finds the hull on rounded coordinates; the planes come out within 0.1 mm of the
  // exact vertices and contain every one of them.
  const std::string dir = std::string(PROPS_SOURCE_DIR) + "/models/robots/";
  for (const char* file :
       {"ros-industrial_kuka_experimental/kuka_kr6_support/meshes/kr6_agilus/collision/link_3.stl",
        "ros-industrial_fanuc/fanuc_m10ia_support/meshes/m10ia/collision/link_4.stl",
        "ros-industrial_motoman/motoman_mh5_support/meshes/mh5/collision/MH5_BASE_AXIS.stl"}) {
    TriangleMesh m = readStl(dir + file);
    m.weld();
    const ConvexPolyhedron h = convexHull(m.vertices);
    EXPECT_LT(h.planeShift(), 1e-4) << file;
    for (const Vec3& v : m.vertices) ASSERT_TRUE(h.contains(v, 1e-12)) << file;
  }
}

TEST(Hull, FlatPointsAreRejected) {
  const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.5, 0.5, 0}};
  EXPECT_THROW(convexHull(pts), std::invalid_argument);
}

// A closed, thin L-shaped prism: far from convex (its hull is 64 % larger).
TriangleMesh lPrism() {
  const double xy[6][2] = {{0, 0}, {2, 0}, {2, 0.5}, {0.5, 0.5}, {0.5, 2}, {0, 2}};
  TriangleMesh m;
  for (double z : {0.0, 0.5}) {
    for (const auto& p : xy) m.vertices.emplace_back(0.1 * p[0], 0.1 * p[1], 0.1 * z);
  }
  for (int i = 1; i + 1 < 6; ++i) {
    m.triangles.emplace_back(0, i + 1, i);      // bottom, facing -z
    m.triangles.emplace_back(6, 6 + i, 7 + i);  // top, facing +z
  }
  for (int i = 0; i < 6; ++i) {
    const int j = (i + 1) % 6;
    m.triangles.emplace_back(i, j, 6 + j);
    m.triangles.emplace_back(i, 6 + j, 6 + i);
  }
  return m;
}

TEST(Hull, ConcaveMeshIsDecomposedAndCovered) {
  const TriangleMesh m = lPrism();
  ASSERT_TRUE(m.closed());
  ConvexPiecesReport report;
  const ConvexUnion u = convexPieces(m, DecompositionOptions{}, &report);
  EXPECT_NEAR(report.concavity, 1.0 - 1.75 / 2.875, 1e-9);
  EXPECT_TRUE(report.decomposed);
  EXPECT_GE(u.pieces.size(), 2u);
  // Every mesh vertex lies in some piece, and the reflex corner's outside is left out.
  for (const Vec3& v : m.vertices) {
    bool inside = false;
    for (const auto& piece : u.pieces) inside = inside || piece.contains(v, 1e-9);
    EXPECT_TRUE(inside);
  }
  const Vec3 notch(0.12, 0.12, 0.025);
  for (const auto& piece : u.pieces) EXPECT_FALSE(piece.contains(notch));
}

TEST(Hull, DecompositionCanBeTurnedOff) {
  DecompositionOptions off;
  off.enabled = false;
  ConvexPiecesReport report;
  const ConvexUnion u = convexPieces(lPrism(), off, &report);
  EXPECT_EQ(u.pieces.size(), 1u);
  EXPECT_FALSE(report.decomposed);
}

}  // namespace
}  // namespace props
