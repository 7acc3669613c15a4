#include "twin/collision/exact_check.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btTriangleShape.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

namespace props {
namespace {

btVector3 toBt(const Vec3& v) {
  return btVector3(static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()),
                   static_cast<btScalar>(v.z()));
}

btTransform toBt(const Iso3& X) {
  const Mat3& R = X.linear();
  btMatrix3x3 B(static_cast<btScalar>(R(0, 0)), static_cast<btScalar>(R(0, 1)),
                static_cast<btScalar>(R(0, 2)), static_cast<btScalar>(R(1, 0)),
                static_cast<btScalar>(R(1, 1)), static_cast<btScalar>(R(1, 2)),
                static_cast<btScalar>(R(2, 0)), static_cast<btScalar>(R(2, 1)),
                static_cast<btScalar>(R(2, 2)));
  return btTransform(B, toBt(Vec3(X.translation())));
}

// Adds u (normalized) unless it is parallel to one already kept.
void addDirection(std::vector<Vec3>& dirs, const Vec3& u) {
  const double n = u.norm();
  if (n < 1e-12) return;
  const Vec3 v = u / n;
  for (const Vec3& w : dirs) {
    if (std::abs(std::abs(v.dot(w)) - 1.0) < 1e-12) return;
  }
  dirs.push_back(v);
}

// The interval of the posed vertices projected on the world axis u.
void project(const ExactShape& s, const Iso3& X, const Vec3& u_W, double& low, double& high) {
  const Vec3 u_L = X.linear().transpose() * u_W;
  const double offset = u_W.dot(X.translation());
  low = std::numeric_limits<double>::infinity();
  high = -low;
  for (const Vec3& v : s.vertices()) {
    const double x = u_L.dot(v);
    low = std::min(low, x);
    high = std::max(high, x);
  }
  low += offset;
  high += offset;
}

double separationOn(const Vec3& u_W, const ExactShape& a, const Iso3& X_WA, const ExactShape& b,
                    const Iso3& X_WB) {
  double la, ha, lb, hb;
  project(a, X_WA, u_W, la, ha);
  project(b, X_WB, u_W, lb, hb);
  return std::max(lb - ha, la - hb);
}

}  // namespace

ExactShape::ExactShape(const ConvexPolyhedron& O) : vertices_(O.vertices()) {
  for (const Plane& p : O.planes()) addDirection(normals_, p.n);
  // An edge lies where two planes share at least two vertices.
  const double tol = 1e-7 * std::max(1e-3, O.bounds().sizes().maxCoeff());
  const auto& planes = O.planes();
  for (std::size_t i = 0; i < planes.size(); ++i) {
    for (std::size_t j = i + 1; j < planes.size(); ++j) {
      int shared = 0;
      for (const Vec3& v : vertices_) {
        if (std::abs(planes[i].n.dot(v) - planes[i].d) <= tol &&
            std::abs(planes[j].n.dot(v) - planes[j].d) <= tol) {
          ++shared;
        }
      }
      if (shared >= 2) addDirection(edges_, planes[i].n.cross(planes[j].n));
    }
  }
  finish();
  auto hull = std::make_unique<btConvexHullShape>();
  for (const Vec3& v : vertices_) hull->addPoint(toBt(Vec3(v - centre_)), false);
  hull->recalcLocalAabb();
  hull->setMargin(0);
  shape_ = std::move(hull);
}

ExactShape::ExactShape(const Vec3& a, const Vec3& b, const Vec3& c) : vertices_{a, b, c} {
  addDirection(normals_, (b - a).cross(c - a));
  addDirection(edges_, b - a);
  addDirection(edges_, c - b);
  addDirection(edges_, a - c);
  finish();
  auto tri = std::make_unique<btTriangleShape>(toBt(Vec3(a - centre_)), toBt(Vec3(b - centre_)),
                                               toBt(Vec3(c - centre_)));
  tri->setMargin(0);
  shape_ = std::move(tri);
}

void ExactShape::finish() {
  centre_ = Vec3::Zero();
  for (const Vec3& v : vertices_) centre_ += v;
  centre_ /= static_cast<double>(vertices_.size());
}

ExactShape::~ExactShape() = default;
ExactShape::ExactShape(ExactShape&&) noexcept = default;
ExactShape& ExactShape::operator=(ExactShape&&) noexcept = default;

double bulletDistance(const ExactShape& a, const Iso3& X_WA, const ExactShape& b,
                      const Iso3& X_WB) {
  // Bullet's local origins are the shapes' centres; the world is shifted to their midpoint.
  const Vec3 ca = X_WA * a.centre(), cb = X_WB * b.centre();
  const Vec3 mid = 0.5 * (ca + cb);
  Iso3 XA = Iso3::Identity(), XB = Iso3::Identity();
  XA.linear() = X_WA.linear();
  XA.translation() = ca - mid;
  XB.linear() = X_WB.linear();
  XB.translation() = cb - mid;
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  btGjkPairDetector gjk(&a.bullet(), &b.bullet(), &simplex, &epa);
  btDiscreteCollisionDetectorInterface::ClosestPointInput input;
  input.m_transformA = toBt(XA);
  input.m_transformB = toBt(XB);
  btPointCollector result;
  gjk.getClosestPoints(input, result, nullptr);
  if (!result.m_hasResult) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(result.m_distance);
}

double satSeparation(const ExactShape& a, const Iso3& X_WA, const ExactShape& b,
                     const Iso3& X_WB) {
  double best = -std::numeric_limits<double>::infinity();
  for (const Vec3& n : a.normals()) best = std::max(best, separationOn(X_WA.linear() * n, a, X_WA, b, X_WB));
  for (const Vec3& n : b.normals()) best = std::max(best, separationOn(X_WB.linear() * n, a, X_WA, b, X_WB));
  for (const Vec3& ea : a.edges()) {
    const Vec3 ea_W = X_WA.linear() * ea;
    for (const Vec3& eb : b.edges()) {
      const Vec3 axis = ea_W.cross(X_WB.linear() * eb);
      const double n = axis.norm();
      if (n < 1e-9) continue;  // parallel edges: covered by the face normals
      best = std::max(best, separationOn(axis / n, a, X_WA, b, X_WB));
    }
  }
  return best;
}

bool exactWithin(const ExactShape& a, const Iso3& X_WA, const ExactShape& b, const Iso3& X_WB,
                 double clearance, ExactCounters* counters) {
  if (counters) ++counters->gjk;
  const double d = bulletDistance(a, X_WA, b, X_WB);
  const double band = kBulletBandM;
  if (std::isfinite(d) && d > clearance + band) return false;
  if (std::isfinite(d) && d < clearance - band) return true;
  if (counters) ++counters->sat;
  return satSeparation(a, X_WA, b, X_WB) <= clearance;
}

}  // namespace props
