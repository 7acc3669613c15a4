#include "twin/collision/exact_check.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btTriangleShape.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpa2.h>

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

ExactShape::ExactShape(const ConvexPolyhedron& O) : vertices_(O.vertices()), planes_(O.planes()) {
  for (const Plane& p : O.planes()) addDirection(normals_, p.n);
  // An edge lies where two planes share at least two vertices: count the plane pairs at each
  // vertex (O(planes x vertices), not O(planes^2 x vertices)).
  const double tol = 1e-7 * std::max(1e-3, O.bounds().sizes().maxCoeff());
  const auto& planes = O.planes();
  std::map<std::pair<int, int>, int> shared;
  std::vector<int> at;
  for (const Vec3& v : vertices_) {
    at.clear();
    for (int k = 0; k < static_cast<int>(planes.size()); ++k) {
      if (std::abs(planes[k].n.dot(v) - planes[k].d) <= tol) at.push_back(k);
    }
    for (std::size_t x = 0; x < at.size(); ++x) {
      for (std::size_t y = x + 1; y < at.size(); ++y) ++shared[{at[x], at[y]}];
    }
  }
  for (const auto& [key, count] : shared) {
    if (count < 2) continue;
    const Vec3 dir = planes[key.first].n.cross(planes[key.second].n);
    if (dir.norm() < 1e-12) continue;
    edges_.push_back({dir.normalized(), planes[key.first].n, planes[key.second].n});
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
  for (const Vec3& e : {Vec3(b - a), Vec3(c - b), Vec3(a - c)}) {
    edges_.push_back({e.normalized(), Vec3::Zero(), Vec3::Zero()});
  }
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

BulletResult bulletGjk(const ExactShape& a, const Iso3& X_WA, const ExactShape& b,
                       const Iso3& X_WB) {
  // Bullet's local origins are the shapes' centres; the world is shifted to their midpoint.
  const Vec3 ca = X_WA * a.centre(), cb = X_WB * b.centre();
  const Vec3 mid = 0.5 * (ca + cb);
  Iso3 XA = Iso3::Identity(), XB = Iso3::Identity();
  XA.linear() = X_WA.linear();
  XA.translation() = ca - mid;
  XB.linear() = X_WB.linear();
  XB.translation() = cb - mid;
  const btTransform TA = toBt(XA), TB = toBt(XB);
  const btVector3 guess = toBt(Vec3(cb - ca));
  btGjkEpaSolver2::sResults res;
  BulletResult out;
  if (btGjkEpaSolver2::Distance(&a.bullet(), TA, &b.bullet(), TB, guess, res)) {
    out.status = BulletResult::kSeparated;
    out.distance = static_cast<double>(res.distance);
    const btVector3 w = res.witnesses[1] - res.witnesses[0];
    out.axis_W = Vec3(w.x(), w.y(), w.z());
    out.witness_a = mid + Vec3(res.witnesses[0].x(), res.witnesses[0].y(), res.witnesses[0].z());
    out.witness_b = mid + Vec3(res.witnesses[1].x(), res.witnesses[1].y(), res.witnesses[1].z());
    return out;
  }
  if (res.status == btGjkEpaSolver2::sResults::GJK_Failed) return out;  // kFailed
  // GJK says the shapes overlap (or lie within its tolerance): EPA for the depth.
  if (btGjkEpaSolver2::Penetration(&a.bullet(), TA, &b.bullet(), TB, guess, res, false) &&
      res.status == btGjkEpaSolver2::sResults::Penetrating) {
    out.status = BulletResult::kPenetrating;
    out.distance = static_cast<double>(res.distance);  // negative: the depth
    out.witness_a = mid + Vec3(res.witnesses[0].x(), res.witnesses[0].y(), res.witnesses[0].z());
    out.witness_b = mid + Vec3(res.witnesses[1].x(), res.witnesses[1].y(), res.witnesses[1].z());
  }
  return out;
}

double bulletDistance(const ExactShape& a, const Iso3& X_WA, const ExactShape& b,
                      const Iso3& X_WB) {
  const BulletResult r = bulletGjk(a, X_WA, b, X_WB);
  return r.status == BulletResult::kFailed ? std::numeric_limits<double>::quiet_NaN() : r.distance;
}

double satSeparation(const ExactShape& a, const Iso3& X_WA, const ExactShape& b, const Iso3& X_WB) {
  double best = -std::numeric_limits<double>::infinity();
  for (const Vec3& n : a.normals()) {
    best = std::max(best, separationOn(X_WA.linear() * n, a, X_WA, b, X_WB));
  }
  for (const Vec3& n : b.normals()) {
    best = std::max(best, separationOn(X_WB.linear() * n, a, X_WA, b, X_WB));
  }
  const bool prune = !a.flat() && !b.flat();
  for (const ExactShape::Edge& ea : a.edges()) {
    const Vec3 da = X_WA.linear() * ea.dir;
    const Vec3 na1 = X_WA.linear() * ea.n1, na2 = X_WA.linear() * ea.n2;
    for (const ExactShape::Edge& eb : b.edges()) {
      if (prune) {
        // Only edge pairs whose Gauss-map arcs cross (a face of the Minkowski difference A - B)
        // can give the separating axis (Gregorius, GDC 2013).
        const Vec3 c = -(X_WB.linear() * eb.n1), d = -(X_WB.linear() * eb.n2);
        const Vec3 bxa = na2.cross(na1), dxc = d.cross(c);
        const double cba = c.dot(bxa), dba = d.dot(bxa), adc = na1.dot(dxc), bdc = na2.dot(dxc);
        if (!(cba * dba < 0.0 && adc * bdc < 0.0 && cba * bdc > 0.0)) continue;
      }
      const Vec3 axis = da.cross(X_WB.linear() * eb.dir);
      const double n = axis.norm();
      if (n < 1e-9) continue;  // parallel edges: covered by the face normals
      best = std::max(best, separationOn(axis / n, a, X_WA, b, X_WB));
    }
  }
  return best;
}

namespace {

// True when p (world) satisfies every plane of s posed at X within tol (a triangle: never).
bool insidePosed(const ExactShape& s, const Iso3& X, const Vec3& p, double tol) {
  if (s.flat()) return false;
  const Vec3 p_L = X.inverse() * p;
  for (const Plane& pl : s.planes()) {
    if (pl.n.dot(p_L) > pl.d + tol) return false;
  }
  return true;
}

}  // namespace

bool exactWithin(const ExactShape& a, const Iso3& X_WA, const ExactShape& b, const Iso3& X_WB,
                 double clearance, ExactCounters* counters) {
  if (counters) ++counters->gjk;
  const BulletResult r = bulletGjk(a, X_WA, b, X_WB);
  const double band = kBulletBandM;
  if (r.status == BulletResult::kSeparated) {
    // Bullet's separating direction, checked in double precision, proves the gap.
    const double n = r.axis_W.norm();
    if (n > 0.0 && separationOn(r.axis_W / n, a, X_WA, b, X_WB) > clearance) return false;
    if (r.distance < clearance - band) return true;
  } else if (r.status == BulletResult::kPenetrating &&
             r.distance < std::min(clearance, 0.0) - band) {
    return true;
  }
  // A point of both, checked in double precision, proves contact: Bullet's witness points and
  // their midpoint.
  if (r.status != BulletResult::kFailed && clearance <= kContactTolM) {
    for (const Vec3& p : {r.witness_a, r.witness_b, Vec3(0.5 * (r.witness_a + r.witness_b))}) {
      if (insidePosed(a, X_WA, p, clearance) && insidePosed(b, X_WB, p, clearance)) return true;
    }
  }
  if (counters) ++counters->sat;
  return satSeparation(a, X_WA, b, X_WB) <= clearance;
}

}  // namespace props
