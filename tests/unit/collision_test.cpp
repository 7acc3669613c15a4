// Collision checking (twin/core/pierce_point, twin/collision): polyhedra from planes alone and
// their rejections, the pierce-point test (eq. 1-5) and where it fails, the exact check, the
// hybrid's agreement with the exact check and with an independent vertex-enumeration reference,
// the cell query (tool tip excluded from the die, holder not), the die as a solid (a shell of
// prisms, ray parity inside) and the motion check.

#include <cmath>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "tests/unit/default_cell.h"
#include "twin/collision/cell_collision.h"
#include "twin/collision/die_solid.h"
#include "twin/collision/pair_check.h"
#include "twin/collision/pierce_calibration.h"
#include "twin/core/pierce_point.h"
#include "twin/core/primitives.h"
#include "twin/scenario/scenario_loader.h"
#include "twin/urdf/urdf_loader.h"

namespace props {
namespace {

const std::string kSource = PROPS_SOURCE_DIR;

// The independent reference: two convex polyhedra meet iff the planes of both, together, have a
// common vertex (a non-empty bounded polyhedron has one). Every triple of planes, in double.
bool referenceCollide(const ConvexPolyhedron& a, const ConvexPolyhedron& b, double tol = 1e-9) {
  std::vector<Plane> all = a.planes();
  all.insert(all.end(), b.planes().begin(), b.planes().end());
  for (std::size_t i = 0; i < all.size(); ++i) {
    for (std::size_t j = i + 1; j < all.size(); ++j) {
      const Vec3 nij = all[i].n.cross(all[j].n);
      for (std::size_t k = j + 1; k < all.size(); ++k) {
        const double det = nij.dot(all[k].n);
        if (std::abs(det) < 1e-12) continue;
        const Vec3 x = (all[i].d * all[j].n.cross(all[k].n) + all[j].d * all[k].n.cross(all[i].n) +
                        all[k].d * nij) /
                       det;
        bool inside = true;
        for (const Plane& p : all) inside = inside && p.n.dot(x) <= p.d + tol;
        if (inside) return true;
      }
    }
  }
  return false;
}

bool check(const ConvexUnion& a, const ConvexUnion& b, CollisionMethod m, double eps = 0.0) {
  return partsCollide(PreparedPart(a), PreparedPart(b), m, eps);
}

ConvexUnion box(const Vec3& size, const Vec3& at, const Vec3& rpy = Vec3::Zero()) {
  return ConvexUnion{{makeBox(size, poseFromXyzRpy(at, rpy))}};
}

std::string errorOf(std::vector<Plane> planes) {
  try {
    ConvexPolyhedron::fromPlanes(std::move(planes));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

std::vector<Plane> unitCubePlanes() {
  return {{Vec3::UnitX(), 0.5},  {-Vec3::UnitX(), 0.5}, {Vec3::UnitY(), 0.5},
          {-Vec3::UnitY(), 0.5}, {Vec3::UnitZ(), 0.5},  {-Vec3::UnitZ(), 0.5}};
}

TEST(Collision, PolyhedronFromPlanesEnumeratesVerticesAndDropsRedundantPlanes) {
  std::vector<Plane> planes = unitCubePlanes();
  planes.push_back({Vec3(1, 1, 1).normalized(), 5.0});  // far away: redundant
  planes[0].n *= 3.0;                                   // not unit: normalized, d too
  planes[0].d *= 3.0;
  const ConvexPolyhedron O = ConvexPolyhedron::fromPlanes(planes);
  EXPECT_EQ(O.vertices().size(), 8u);
  EXPECT_EQ(O.planes().size(), 6u);
  EXPECT_NEAR(O.volume(), 1.0, 1e-12);
  EXPECT_LT(O.centroid().norm(), 1e-12);
}

TEST(Collision, DegenerateHalfSpacesAreRejectedWithClearErrors) {
  std::vector<Plane> zero = unitCubePlanes();
  zero[2].n = Vec3::Zero();
  EXPECT_EQ(errorOf(zero), "plane 2 has a zero normal");
  std::vector<Plane> open = unitCubePlanes();
  open.pop_back();  // no floor: open towards -z
  open.push_back({Vec3(1, 1, 0).normalized(), 2.0});
  EXPECT_NE(errorOf(open).find("the half-spaces are unbounded (open towards"), std::string::npos)
      << errorOf(open);
  std::vector<Plane> empty = unitCubePlanes();
  empty[0] = {Vec3::UnitX(), -0.7};  // x <= -0.7 and x >= -0.5
  EXPECT_EQ(errorOf(empty), "the half-spaces are empty (no point satisfies all of them)");
  std::vector<Plane> flat = unitCubePlanes();
  flat[0] = {Vec3::UnitX(), -0.5};  // x = -0.5 exactly: a square, no volume
  EXPECT_NE(errorOf(flat).find("bound no volume"), std::string::npos) << errorOf(flat);
  EXPECT_NE(errorOf({{Vec3::UnitX(), 1.0}}).find("at least 4 planes"), std::string::npos);
}

TEST(Collision, PiercePointsLieOnTheSegmentBetweenCentroids) {
  const ConvexPolyhedron a = makeBox(Vec3(1, 1, 1));
  const ConvexPolyhedron b = makeBox(Vec3(1, 1, 1), poseFromXyzRpy(Vec3(3, 0, 0), Vec3::Zero()));
  const PiercePoints p = piercePoints(viewOf(a), viewOf(b));
  EXPECT_LT((p.X1 - Vec3(0.5, 0, 0)).norm(), 1e-15);
  EXPECT_LT((p.X2 - Vec3(2.5, 0, 0)).norm(), 1e-15);
  EXPECT_NEAR(p.gap(), 2.0, 1e-15);
  // Eq. 4-5: X1 enters O2 once O2 grows by the gap.
  EXPECT_FALSE(pierceCollide(viewOf(a), viewOf(b), 1.99));
  EXPECT_TRUE(pierceCollide(viewOf(a), viewOf(b), 2.0));
}

TEST(Collision, FacesTouchingCollideAndAGapDoesNot) {
  const ConvexUnion a = box(Vec3(1, 1, 1), Vec3::Zero());
  const ConvexUnion touching = box(Vec3(1, 0.4, 0.4), Vec3(1.0, 0.2, -0.1));
  const ConvexUnion apart = box(Vec3(1, 0.4, 0.4), Vec3(1.0 + 1e-6, 0.2, -0.1));
  for (CollisionMethod m : {CollisionMethod::kExact, CollisionMethod::kHybrid}) {
    EXPECT_TRUE(check(a, touching, m)) << toString(m);
    EXPECT_FALSE(check(a, apart, m)) << toString(m);
  }
  EXPECT_TRUE(referenceCollide(a.pieces[0], touching.pieces[0]));
  EXPECT_FALSE(referenceCollide(a.pieces[0], apart.pieces[0]));
  // Touching along an edge only, at an angle.
  const ConvexUnion edge =
      box(Vec3(1, 1, 1), Vec3(0.5 + std::sqrt(0.5), 0, 0), Vec3(0, 0, 0.25 * M_PI));
  EXPECT_TRUE(check(a, edge, CollisionMethod::kHybrid));
  EXPECT_TRUE(check(a, edge, CollisionMethod::kExact));
}

TEST(Collision, OnePartInsideTheOther) {
  const ConvexUnion big = box(Vec3(2, 2, 2), Vec3::Zero());
  const ConvexUnion small = box(Vec3(0.1, 0.1, 0.1), Vec3(0.8, -0.7, 0.5), Vec3(0.3, 0.2, 0.1));
  for (CollisionMethod m :
       {CollisionMethod::kPierce, CollisionMethod::kExact, CollisionMethod::kHybrid}) {
    EXPECT_TRUE(check(big, small, m)) << toString(m);
    EXPECT_TRUE(check(small, big, m)) << toString(m);
  }
}

TEST(Collision, LongThinPartFoolsPierceButNotHybrid) {
  // Two bars of aspect 10 crossing near one's end: the centroid segment runs far from the
  // overlap, so the pierce points are 0.9 m apart although the bars overlap.
  const ConvexUnion a = box(Vec3(2.0, 0.2, 0.2), Vec3::Zero());
  const ConvexUnion b = box(Vec3(0.2, 2.0, 0.2), Vec3(0.9, 1.05, 0.0));
  EXPECT_TRUE(referenceCollide(a.pieces[0], b.pieces[0]));
  EXPECT_FALSE(check(a, b, CollisionMethod::kPierce, 0.05));
  EXPECT_TRUE(check(a, b, CollisionMethod::kExact));
  EXPECT_TRUE(check(a, b, CollisionMethod::kHybrid));
  // Moved just clear, all agree.
  const ConvexUnion c = box(Vec3(0.2, 2.0, 0.2), Vec3(0.9, 1.1 + 1e-4, 0.0));
  EXPECT_FALSE(check(a, c, CollisionMethod::kHybrid));
  EXPECT_FALSE(check(a, c, CollisionMethod::kExact));
}

TEST(Collision, UnionOfAnLShape) {
  // An L of two boxes: a foot along x and a leg along z; its concave corner is empty.
  ConvexUnion L;
  L.pieces.push_back(makeBox(Vec3(1.0, 0.2, 0.2), poseFromXyzRpy(Vec3(0.5, 0, 0.1), Vec3::Zero())));
  L.pieces.push_back(makeBox(Vec3(0.2, 0.2, 1.0), poseFromXyzRpy(Vec3(0.1, 0, 0.5), Vec3::Zero())));
  // In the corner, clear of both members (the hull of the L would contain it).
  const ConvexUnion in_corner = box(Vec3(0.3, 0.1, 0.3), Vec3(0.6, 0, 0.6));
  // Touching only the leg.
  const ConvexUnion on_leg = box(Vec3(0.1, 0.1, 0.1), Vec3(0.25, 0, 0.9));
  for (CollisionMethod m : {CollisionMethod::kExact, CollisionMethod::kHybrid}) {
    EXPECT_FALSE(check(L, in_corner, m)) << toString(m);
    EXPECT_TRUE(check(L, on_leg, m)) << toString(m);
    EXPECT_TRUE(check(on_leg, L, m)) << toString(m);
  }
}

// Random convex polytopes: tangent planes of an ellipsoid with axes of aspect 1 to 5.
ConvexPolyhedron randomPolytope(std::mt19937_64& rng, double size) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), aspect(1.0, 5.0);
  const Vec3 axes(size, size / aspect(rng), size / aspect(rng));
  std::vector<Plane> planes;
  const int count = 6 + static_cast<int>(rng() % 14);
  for (int i = 0; i < count; ++i) {
    Vec3 d(u(rng), u(rng), u(rng));
    if (i < 6) d = (i % 2 ? -1.0 : 1.0) * Vec3::Unit(i / 2);
    d.normalize();
    // The tangent plane of the ellipsoid at the point in direction d.
    const Vec3 p =
        axes.cwiseProduct(d) / axes.cwiseProduct(d).norm() * axes.norm() / std::sqrt(3.0);
    const Vec3 n = p.cwiseQuotient(axes.cwiseProduct(axes)).normalized();
    planes.push_back({n, n.dot(p)});
  }
  const Iso3 X = poseFromXyzRpy(Vec3::Zero(), Vec3(3 * u(rng), 3 * u(rng), 3 * u(rng)));
  return ConvexPolyhedron::fromPlanes(planes).transformed(X);
}

TEST(Collision, HybridAndExactEqualTheReferenceOnRandomNearContactPairs) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int collide = 0, disagree_exact = 0, disagree_hybrid = 0;
  const int n = 1500;
  for (int i = 0; i < n; ++i) {
    const ConvexPolyhedron a = randomPolytope(rng, 0.3);
    ConvexPolyhedron b = randomPolytope(rng, 0.3);
    // Slide b towards a along a random direction until they just touch (bisection on the
    // reference), then offset by a small random gap or overlap.
    const Vec3 dir = Vec3(u(rng), u(rng), u(rng)).normalized();
    double lo = 0.0, hi = 2.0;
    for (int k = 0; k < 40; ++k) {
      const double mid = 0.5 * (lo + hi);
      Iso3 T = Iso3::Identity();
      T.translation() = mid * dir;
      (referenceCollide(a, b.transformed(T)) ? lo : hi) = mid;
    }
    Iso3 T = Iso3::Identity();
    T.translation() = (hi + 0.003 * u(rng)) * dir;
    b = b.transformed(T);
    const bool ref = referenceCollide(a, b);
    collide += ref;
    const ConvexUnion A{{a}}, B{{b}};
    disagree_exact += check(A, B, CollisionMethod::kExact) != ref;
    disagree_hybrid += check(A, B, CollisionMethod::kHybrid) != ref;
  }
  EXPECT_EQ(disagree_exact, 0);
  EXPECT_EQ(disagree_hybrid, 0);
  EXPECT_GT(collide, n / 4);  // both outcomes are well represented
  EXPECT_LT(collide, 3 * n / 4);
}

TEST(Collision, BulletDecidesOutsideItsBandAndTheAxesInside) {
  // Bullet is single precision here: gaps in its band go to the separating-axis test.
  const ExactShape a(makeBox(Vec3(1, 1, 1)));
  const ExactShape b(makeBox(Vec3(0.5, 0.5, 0.5)));
  for (double gap : {1e-1, 1e-3, 1e-5, 1e-7}) {
    Iso3 X = Iso3::Identity();
    X.translation() = Vec3(0.75 + gap, 0.1, 0.0);
    const double d = bulletDistance(a, Iso3::Identity(), b, X);
    EXPECT_NEAR(satSeparation(a, Iso3::Identity(), b, X), gap, 1e-12);
    if (gap > kBulletBandM) {
      EXPECT_NEAR(d, gap, 0.1 * gap) << gap;
    }
    EXPECT_FALSE(exactWithin(a, Iso3::Identity(), b, X)) << gap;
    X.translation().x() = 0.75 - gap;
    EXPECT_TRUE(exactWithin(a, Iso3::Identity(), b, X)) << gap;
  }
}

TEST(Collision, ATriangleJustAboveABoxIsClearAndJustInsideItIsNot) {
  // A die facet a hair above or below a part's face: in Bullet's band, so decided by the witness
  // points and the separating axes. A triangle contains only its own points.
  const ExactShape box(makeBox(Vec3(1, 1, 1)));
  for (double gap : {1e-5, 1e-6, 1e-7, 1e-8}) {
    for (double tilt : {0.0, 0.3}) {
      // A large facet, tilted about y and touching the box's top (z = 0.5) at its lowest corner.
      const Vec3 a(-0.3, -0.4, 0.0), b(0.4, -0.2, 0.0), c(0.1, 0.45, 0.0);
      Iso3 X = Iso3::Identity();
      X.linear() = Eigen::AngleAxisd(tilt, Vec3::UnitY()).toRotationMatrix();
      double lowest = std::numeric_limits<double>::infinity();
      for (const Vec3& v : {a, b, c}) lowest = std::min(lowest, (X.linear() * v).z());
      for (double sign : {1.0, -1.0}) {
        X.translation() = Vec3(0.0, 0.0, 0.5 + sign * gap - lowest);
        const ExactShape tri(X * a, X * b, X * c);
        EXPECT_EQ(exactWithin(box, Iso3::Identity(), tri, Iso3::Identity()), sign < 0.0)
            << "gap " << sign * gap << " tilt " << tilt;
      }
    }
  }
}

// The default cell with a synthetic die: a closed box mesh standing on the table.
TriangleMesh boxMesh(const Vec3& low, const Vec3& high) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back(i & 1 ? high.x() : low.x(), i & 2 ? high.y() : low.y(),
                            i & 4 ? high.z() : low.z());
  }
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  return m;
}

// The tool tip's centre in the world at q.
Vec3 tipAt(const DefaultCell& c, const Eigen::VectorXd& q) {
  return c.scenario.cell.robot.X_WB * forwardKinematics(c.robot.chain, q) *
         c.scenario.cell.tool.X_FT * c.scenario.cell.tool.X_TC.translation();
}

// A pose of the default arm with its tool pointing down and forward, clear of the cell.
Eigen::VectorXd toolDownPose() {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[1] = 0.5;
  q[2] = -0.3;
  q[4] = -1.2;
  return q;
}

// The tool frame T in the world at q.
Iso3 toolFrame(const DefaultCell& c, const Eigen::VectorXd& q) {
  return c.scenario.cell.robot.X_WB * forwardKinematics(c.robot.chain, q) *
         c.scenario.cell.tool.X_FT;
}

bool anyWithBody(const CellCollision& cc, const std::vector<CellContact>& contacts, CellBody kind,
                 const std::string& body) {
  for (const CellContact& c : contacts) {
    if (c.other_kind == kind && cc.robotPieces()[c.robot_piece].body.rfind(body, 0) == 0) {
      return true;
    }
  }
  return false;
}

TEST(Collision, CellExcludesTheTipsContactWithTheDieButNotTheHolders) {
  const DefaultCell c;
  const Eigen::VectorXd q = toolDownPose();
  // Dies built in the tool frame T: boxes across the tool axis beyond the tip.
  const Tool& tool = c.scenario.cell.tool;
  const Iso3 X_WT = toolFrame(c, q);
  const double tip_z = tool.X_TC.translation().z(), r = tool.tip_radius_m;
  auto dieFrom = [&](double z_low) {
    TriangleMesh m = boxMesh(Vec3(-0.05, -0.05, z_low), Vec3(0.05, 0.05, tip_z + 0.2));
    for (Vec3& v : m.vertices) v = X_WT * v;
    return m;
  };
  // The tip sphere presses 2 mm into the die's face: only the tip touches it.
  const CellCollision cell(c.robot, c.scenario.cell, dieFrom(tip_z + r - 0.002));
  auto data = cell.makeData();
  std::vector<CellContact> contacts;
  cell.collides(q, *data, contacts);
  for (const CellContact& k : contacts) ADD_FAILURE() << cell.describe(k);
  // A die whose face lies across the holder (20 mm short of its end): the tool body is reported.
  const CellCollision cell2(c.robot, c.scenario.cell, dieFrom(tip_z - 0.03));
  auto data2 = cell2.makeData();
  cell2.collides(q, *data2, contacts);
  EXPECT_TRUE(anyWithBody(cell2, contacts, CellBody::kDie, "tool:")) << contacts.size();
  EXPECT_FALSE(anyWithBody(cell2, contacts, CellBody::kDie, "tool_tip"));
}

// Random configurations within the joint limits of the default arm.
std::vector<Eigen::VectorXd> randomConfigurations(const RobotModel& robot, int count,
                                                  unsigned seed) {
  std::mt19937_64 rng(seed);
  std::vector<Eigen::VectorXd> out;
  for (int i = 0; i < count; ++i) out.push_back(randomConfiguration(robot.chain, rng));
  return out;
}

TEST(Collision, CellHybridAgreesWithExactOverRandomConfigurations) {
  const DefaultCell c;
  const Vec3 die = c.scenario.cell.die.X_WD.translation();
  const TriangleMesh die_W = boxMesh(die - Vec3(0.2, 0.2, 0.0), die + Vec3(0.2, 0.2, 0.15));
  CellCollision cell(c.robot, c.scenario.cell, die_W);
  auto data = cell.makeData();
  const std::vector<Eigen::VectorXd> configs = randomConfigurations(c.robot, 400, 3);
  std::vector<CellContact> hybrid, exact;
  int colliding = 0;
  for (int i = 0; i < 400; ++i) {
    const Eigen::VectorXd& q = configs[i];
    cell.setMethod(CollisionMethod::kHybrid);
    const bool h = cell.collides(q, *data, hybrid);
    cell.setMethod(CollisionMethod::kExact);
    const bool e = cell.collides(q, *data, exact);
    ASSERT_EQ(h, e) << i;
    ASSERT_EQ(hybrid.size(), exact.size()) << i;
    for (std::size_t k = 0; k < hybrid.size(); ++k) {
      EXPECT_EQ(cell.describe(hybrid[k]), cell.describe(exact[k]));
    }
    EXPECT_EQ(cell.inCollision(q, *data), e);
    colliding += e;
  }
  EXPECT_GT(colliding, 10);
  EXPECT_LT(colliding, 390);
}

// The pairs of parts among a query's contacts.
std::set<std::string> partPairs(const CellCollision& cell, const std::vector<CellContact>& cs) {
  std::set<std::string> out;
  for (const CellContact& c : cs) out.insert(cell.partPair(c));
  return out;
}

TEST(Collision, PierceCalibratedPerPairOfPartsMissesNoneOfItsCollidingPairsOfParts) {
  const DefaultCell c;
  const Vec3 die = c.scenario.cell.die.X_WD.translation();
  const TriangleMesh die_W = boxMesh(die - Vec3(0.2, 0.2, 0.0), die + Vec3(0.2, 0.2, 0.15));
  CellCollision parts(c.robot, c.scenario.cell, die_W);
  const std::vector<Eigen::VectorXd> configs = randomConfigurations(c.robot, 300, 11);
  const PierceCalibration cal = calibratePierce(parts, configs);
  ASSERT_FALSE(cal.entries.empty());
  EXPECT_EQ(cal.configurations, 300);
  for (const auto& e : cal.entries) {
    EXPECT_NEAR(e.eps_d_m, 1.5 * e.needed_m, 1e-15) << e.pair;
    EXPECT_EQ(e.pair.find('#'), std::string::npos) << e.pair;  // pairs of parts, not members
  }
  // On the configurations it was calibrated on, pierce reports every pair of parts that the
  // exact check finds colliding (and so every colliding configuration).
  auto data = parts.makeData();
  std::vector<CellContact> exact, pierce;
  int colliding = 0;
  for (const Eigen::VectorXd& q : configs) {
    parts.setMethod(CollisionMethod::kExact);
    const bool e = parts.collides(q, *data, exact);
    parts.setMethod(CollisionMethod::kPierce);
    const bool p = parts.collides(q, *data, pierce);
    colliding += e;
    EXPECT_TRUE(p || !e);
    const std::set<std::string> reported = partPairs(parts, pierce);
    for (const std::string& pair : partPairs(parts, exact))
      EXPECT_EQ(reported.count(pair), 1u) << pair;
  }
  EXPECT_GT(colliding, 10);
  // Counting misses per pair of members needs at least the margin each pair of parts needs: a
  // pair of parts takes the least margin over its members, colliding or not.
  CellCollision members(c.robot, c.scenario.cell, die_W);
  PierceCalibrationOptions per_member;
  per_member.miss_parts = false;
  const PierceCalibration wide = calibratePierce(members, configs, per_member);
  std::map<std::string, double> eps_of;
  for (const auto& e : wide.entries) eps_of[e.pair] = e.eps_d_m;
  for (const auto& e : cal.entries) {
    ASSERT_EQ(eps_of.count(e.pair), 1u) << e.pair;
    EXPECT_LE(e.eps_d_m, eps_of[e.pair]) << e.pair;
  }
  EXPECT_GT(wide.largest_needed_m, cal.largest_needed_m);
  // Misses per pair of parts with eps_d per pair of members is refused.
  PierceCalibrationOptions bad;
  bad.per_part_pair = false;
  EXPECT_THROW(calibratePierce(members, configs, bad), std::invalid_argument);
}

TEST(Collision, SplitToAspectCutsEqualSlicesThatFillThePiece) {
  // A table board 0.9 x 0.8 x 0.05 m at aspect 2: 9 x 8 members 0.1 x 0.1 x 0.05 m.
  const ConvexPolyhedron board = makeBox(Vec3(0.9, 0.8, 0.05));
  const ConvexUnion members = splitToAspect(board, 2.0, 256);
  ASSERT_EQ(members.pieces.size(), 72u);
  double volume = 0.0;
  for (const ConvexPolyhedron& m : members.pieces) {
    volume += m.volume();
    const Vec3 size = m.bounds().sizes();
    EXPECT_LE(size.maxCoeff(), 2.0 * size.minCoeff() + 1e-12) << size.transpose();
  }
  EXPECT_NEAR(volume, board.volume(), 1e-12);
  // Under a cap on the members: fewer of them, some longer, the same solid.
  const ConvexUnion capped = splitToAspect(board, 2.0, 64);
  EXPECT_LE(capped.pieces.size(), 64u);
  double capped_volume = 0.0;
  for (const ConvexPolyhedron& m : capped.pieces) capped_volume += m.volume();
  EXPECT_NEAR(capped_volume, board.volume(), 1e-12);
}

TEST(Collision, AClosedDieMeshIsASolidOfPrismsCutShortWhereItIsThin) {
  // A 100 x 100 x 10 mm slab: closed, so a solid; its prisms (20 mm asked) stop inside it.
  const TriangleMesh slab = boxMesh(Vec3(0, 0, 0), Vec3(0.1, 0.1, 0.01));
  const DieSolid die(slab, DieSolidOptions{0.02, 0.02});
  ASSERT_TRUE(die.solid());
  std::vector<const btDbvtNode*> stack;
  for (int i = 0; i < die.memberCount(); ++i) {
    EXPECT_GT(die.depth(i), 0.0) << i;
    EXPECT_LE(die.depth(i), 0.02) << i;
    for (int k = 0; k < die.view(i).vertex_count; ++k) {
      const Vec3& v = die.view(i).vertices[k];
      EXPECT_TRUE(v.z() > -1e-9 && v.z() < 0.01 + 1e-9) << i << ": " << v.transpose();
    }
  }
  EXPECT_TRUE(die.contains(Vec3(0.05, 0.05, 0.005), stack));
  EXPECT_TRUE(die.contains(Vec3(0.001, 0.099, 0.009), stack));
  EXPECT_FALSE(die.contains(Vec3(0.05, 0.05, 0.011), stack));
  EXPECT_FALSE(die.contains(Vec3(0.5, 0.05, 0.005), stack));
  // A 2 mm cube sunk 3 mm under the top face touches no triangle, but lies in the shell.
  const ConvexPolyhedron sunk =
      makeBox(Vec3::Constant(0.002), poseFromXyzRpy(Vec3(0.05, 0.05, 0.006), Vec3::Zero()));
  const ExactShape sunk_shape(sunk);
  auto hitsMember = [&](const DieSolid& d) {
    for (int i = 0; i < d.memberCount(); ++i) {
      if (exactWithin(sunk_shape, Iso3::Identity(), d.shape(i), Iso3::Identity())) return true;
    }
    return false;
  };
  EXPECT_TRUE(hitsMember(die));
  EXPECT_FALSE(hitsMember(DieSolid(slab, DieSolidOptions{0.02, 0.0})));  // flat: the old gap
  // Wound inward, the same solid: the volume's sign orients it.
  TriangleMesh inward = slab;
  for (Eigen::Vector3i& t : inward.triangles) std::swap(t[1], t[2]);
  const DieSolid flipped(inward, DieSolidOptions{0.02, 0.02});
  ASSERT_TRUE(flipped.solid());
  EXPECT_TRUE(flipped.contains(Vec3(0.05, 0.05, 0.005), stack));
  EXPECT_GT(flipped.view(0).centroid.z(), 0.0);  // the bottom face's prism, above it
  // Open (its top face left out): a surface of flat triangles with no inside.
  TriangleMesh open = slab;
  open.triangles.erase(open.triangles.begin() + 2, open.triangles.begin() + 4);
  const DieSolid surface(open, DieSolidOptions{0.02, 0.02});
  EXPECT_FALSE(surface.solid());
  EXPECT_EQ(surface.view(0).vertex_count, 3);
  EXPECT_FALSE(surface.contains(Vec3(0.05, 0.05, 0.005), stack));
}

TEST(Collision, ASliversPrismGrownByEpsDStaysNearItsSharpCorners) {
  // A closed tetrahedron whose faces have corners of 6 to 90 degrees, its triangles as given.
  TriangleMesh tetra;
  tetra.vertices = {Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0.1, 0.01, 0), Vec3(0.09, 0.005, 0.03)};
  tetra.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  const DieSolid die(tetra, DieSolidOptions{0.0, 0.002});
  ASSERT_TRUE(die.solid());
  const double eps = 0.001;
  for (int i = 0; i < die.memberCount(); ++i) {
    const ConvexView& v = die.view(i);
    ASSERT_GT(die.depth(i), 0.0) << i;
    // Every plane holds every vertex: the corner bevels change the prism nowhere.
    EXPECT_EQ(v.plane_count, 5);
    EXPECT_EQ(v.bevel_count, 3);
    const int planes = v.plane_count + v.bevel_count;
    for (int k = 0; k < v.vertex_count; ++k) {
      for (int j = 0; j < planes; ++j) {
        EXPECT_LE(v.planes[j].n.dot(v.vertices[k]), v.planes[j].d + 1e-12) << i << " " << j;
      }
    }
    // A point 2 eps_d beyond a top corner, along its bisector, lies outside the prism grown by
    // eps_d (eq. 4), however sharp the corner: without bevels a 6 degree corner grows by 19
    // eps_d.
    for (int k = 0; k < 3; ++k) {
      const Vec3& c = v.vertices[k];
      const Vec3 u =
          ((c - v.vertices[(k + 1) % 3]).normalized() + (c - v.vertices[(k + 2) % 3]).normalized())
              .normalized();
      const Vec3 p = c + 2.0 * eps * u;
      double margin = -1e300;
      for (int j = 0; j < planes; ++j) {
        margin = std::max(margin, v.planes[j].n.dot(p) - v.planes[j].d);
      }
      EXPECT_GT(margin, 1.9 * eps) << "member " << i << " corner " << k;
      // And so the pierce points' test (eq. 4-5) at eps_d leaves a speck there alone.
      const ConvexPolyhedron speck = makeBox(Vec3::Constant(1e-5), poseFromXyzRpy(p, Vec3::Zero()));
      EXPECT_FALSE(pierceCollide(viewOf(speck), v, eps)) << "member " << i << " corner " << k;
      EXPECT_TRUE(pierceCollide(viewOf(speck), v, 2.1 * eps)) << "member " << i << " corner " << k;
    }
  }
}

TEST(Collision, APieceWhollyInsideTheDieIsReportedByEveryMethod) {
  const DefaultCell c;
  const Eigen::VectorXd q = toolDownPose();
  // A die block around the whole tool, its faces more than the prisms' depth from the tool.
  const Iso3 X_WT = toolFrame(c, q);
  TriangleMesh block = boxMesh(Vec3(-0.2, -0.2, -0.1), Vec3(0.2, 0.2, 0.4));
  for (Vec3& v : block.vertices) v = X_WT * v;
  for (double depth : {0.02, 0.0}) {
    CellCollisionOptions options;
    options.die_shell_depth_m = depth;
    CellCollision cell(c.robot, c.scenario.cell, block, options);
    ASSERT_TRUE(cell.dieIsSolid());
    auto data = cell.makeData();
    for (CollisionMethod m :
         {CollisionMethod::kExact, CollisionMethod::kHybrid, CollisionMethod::kPierce}) {
      cell.setMethod(m);
      std::vector<CellContact> contacts;
      EXPECT_TRUE(cell.collides(q, *data, contacts)) << toString(m);
      bool tool_inside = false;
      for (const CellContact& k : contacts) {
        const RobotPiece& p = cell.robotPieces()[k.robot_piece];
        EXPECT_FALSE(p.tool_tip) << cell.describe(k);  // the tip's contact stays excluded
        tool_inside |= k.other == kInsideDie && p.body.rfind("tool:", 0) == 0;
      }
      EXPECT_TRUE(tool_inside) << toString(m) << " depth " << depth;
      EXPECT_TRUE(cell.inCollision(q, *data)) << toString(m);
    }
  }
  // The same block moved 3 m up: the tool is not inside it.
  for (Vec3& v : block.vertices) v += Vec3(0.0, 0.0, 3.0);
  const CellCollision away(c.robot, c.scenario.cell, block);
  auto data = away.makeData();
  EXPECT_FALSE(away.insideDie(X_WT * Vec3(0, 0, 0.1), *data));
}

TEST(Collision, MotionCheckDoesNotStepOverAThinPlate) {
  DefaultCell c;
  Eigen::VectorXd q_a = Eigen::VectorXd::Zero(6), q_b = Eigen::VectorXd::Zero(6);
  q_a[1] = q_b[1] = 0.3;
  q_a[0] = -0.6;
  q_b[0] = 0.6;
  // A 2 mm plate standing where the tool tip passes a third of the way along.
  Eigen::VectorXd q_p = q_a + (1.0 / 3.0) * (q_b - q_a);
  const Vec3 tip = tipAt(c, q_p);
  const Vec3 radial = Vec3(tip.x(), tip.y(), 0.0).normalized();
  Iso3 X = Iso3::Identity();
  X.linear().col(0) = radial;
  X.linear().col(1) = Vec3::UnitZ().cross(radial);
  X.linear().col(2) = Vec3::UnitZ();
  X.translation() = tip;
  CellPart plate;
  plate.name = "plate";
  plate.kind = PartKind::kFixture;
  plate.X_WP = X;
  plate.shape_P.pieces.push_back(makeBox(Vec3(0.3, 0.002, 0.3)));
  c.scenario.cell.parts.push_back(plate);
  const CellCollision cell(c.robot, c.scenario.cell, TriangleMesh{});
  auto data = cell.makeData();
  ASSERT_FALSE(cell.inCollision(q_a, *data));
  ASSERT_FALSE(cell.inCollision(q_b, *data));
  ASSERT_FALSE(cell.inCollision(0.5 * (q_a + q_b), *data));
  const MotionResult hit = cell.checkMotion(q_a, q_b, *data);
  EXPECT_TRUE(hit.collides);
  EXPECT_NEAR(hit.s, 1.0 / 3.0, 0.05);
  c.scenario.cell.parts.pop_back();
  const CellCollision clear(c.robot, c.scenario.cell, TriangleMesh{});
  auto data2 = clear.makeData();
  EXPECT_FALSE(clear.checkMotion(q_a, q_b, *data2).collides);
}

TEST(Collision, MotionCheckRefinesWhereTheMiddleIsClearByLessThanHalfTheSweep) {
  // The plate alone in the cell, a third of the way along: the middle configuration is clear of
  // it by much less than the most any point moves in half the motion, so the check must bisect
  // (a bound taken too small would call the whole motion free from its middle alone).
  DefaultCell c;
  c.scenario.cell.parts.clear();
  Eigen::VectorXd q_a = Eigen::VectorXd::Zero(6), q_b = Eigen::VectorXd::Zero(6);
  q_a[1] = q_b[1] = 0.3;
  q_a[0] = -0.6;
  q_b[0] = 0.6;
  const Vec3 tip = tipAt(c, q_a + (1.0 / 3.0) * (q_b - q_a));
  const Vec3 radial = Vec3(tip.x(), tip.y(), 0.0).normalized();
  CellPart plate;
  plate.name = "plate";
  plate.kind = PartKind::kFixture;
  plate.X_WP.linear().col(0) = radial;
  plate.X_WP.linear().col(1) = Vec3::UnitZ().cross(radial);
  plate.X_WP.linear().col(2) = Vec3::UnitZ();
  plate.X_WP.translation() = tip;
  plate.shape_P.pieces.push_back(makeBox(Vec3(0.1, 0.002, 0.1)));
  c.scenario.cell.parts.push_back(plate);
  const CellCollision cell(c.robot, c.scenario.cell, TriangleMesh{});
  auto data = cell.makeData();
  const Eigen::VectorXd mid = 0.5 * (q_a + q_b);
  ASSERT_FALSE(cell.withinClearance(mid, 0.05, *data)) << "the middle must be clear by 5 cm";
  ASSERT_TRUE(cell.withinClearance(mid, 0.5 * cell.motionBound(q_a, q_b), *data));
  const MotionResult hit = cell.checkMotion(q_a, q_b, *data);
  EXPECT_TRUE(hit.collides);
  EXPECT_NEAR(hit.s, 1.0 / 3.0, 0.05);
}

TEST(Collision, SelfPairsThatAlwaysCollideAreLeftOutAndNamed) {
  // The IRB 2400's wrist links (link_4 and link_6 in its unmodified URDF) have collision meshes
  // that overlap at every configuration: the cell leaves the pair out, names it, and no longer
  // reports it; with sampling off the pair is checked and reported at a random configuration.
  // The Nachi arm has no such pair.
  const Scenario s = loadScenario(kSource + "/scenarios/irb2400.yaml");
  UrdfOptions o;
  o.base_link = s.cell.robot.base_link;
  o.tip_link = s.cell.robot.tip_link;
  const RobotModel irb = loadUrdfRobot(s.cell.robot.urdf_file, o);
  const CellCollision cell(irb, s.cell, TriangleMesh{});
  ASSERT_EQ(cell.ignoredSelfPairs().size(), 1u);
  const CellCollision::IgnoredPair& p = cell.ignoredSelfPairs()[0];
  EXPECT_GE(p.share, 0.95);
  const std::string name = cell.describe({p.a, CellBody::kRobot, p.b});
  EXPECT_NE(name.find("link_4"), std::string::npos) << name;
  EXPECT_NE(name.find("link_6"), std::string::npos) << name;
  CellCollisionOptions all;
  all.self_samples = 0;
  const CellCollision every(irb, s.cell, TriangleMesh{}, all);
  EXPECT_TRUE(every.ignoredSelfPairs().empty());
  EXPECT_EQ(every.selfPairCount(), cell.selfPairCount() + 1);
  Eigen::VectorXd q(6);
  q << 0.3, 0.2, -0.1, 0.5, 0.6, -0.2;
  auto d1 = cell.makeData(), d2 = every.makeData();
  std::vector<CellContact> got, got_all;
  cell.collides(q, *d1, got);
  every.collides(q, *d2, got_all);
  auto hasPair = [&](const CellCollision& cc, const std::vector<CellContact>& cs) {
    for (const CellContact& c : cs) {
      if (c.other_kind == CellBody::kRobot && cc.describe(c) == name) return true;
    }
    return false;
  };
  EXPECT_FALSE(hasPair(cell, got));
  EXPECT_TRUE(hasPair(every, got_all));
  const DefaultCell nachi;
  EXPECT_TRUE(
      CellCollision(nachi.robot, nachi.scenario.cell, TriangleMesh{}).ignoredSelfPairs().empty());
}

}  // namespace
}  // namespace props
