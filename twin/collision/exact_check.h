#pragma once
// The exact check: Bullet's GJK with EPA for penetration (margin 0) on convex polytopes. Debian's
// Bullet is single precision, and its GJK with zero margins can report a gap of a few mm for
// shapes that overlap by as much; so a gap counts only when the separating direction Bullet
// found, checked in double precision, proves it, and a penetration only when deeper than a band.
// The rest is decided by the separating-axis theorem in double precision (face normals and
// edge-pair cross products: exact for convex polyhedra).

#include <memory>
#include <vector>

#include "twin/core/polyhedron.h"

class btConvexShape;

namespace props {

// Two solids collide when their distance is at most the contact tolerance: touching counts.
constexpr double kContactTolM = 1e-9;

// Bullet's single-precision distances are trusted only outside this band (measured: boxes and
// hulls of 0.01-2 m at gaps down to 1e-7 m; see tests/unit/collision_test.cpp).
constexpr double kBulletBandM = 2e-4;

// One convex polytope prepared for Bullet and for the separating-axis test, in its own frame
// (the frame its vertices are given in). Built once; checking allocates nothing.
class ExactShape {
 public:
  // A solid polyhedron (Bullet: btConvexHullShape of its vertices, margin 0).
  explicit ExactShape(const ConvexPolyhedron& O);
  // A triangle, a flat polytope (Bullet: btTriangleShape, margin 0).
  ExactShape(const Vec3& a, const Vec3& b, const Vec3& c);
  ~ExactShape();
  ExactShape(ExactShape&&) noexcept;
  ExactShape& operator=(ExactShape&&) noexcept;

  const Vec3& centre() const { return centre_; }  // the vertex mean, Bullet's local origin
  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<Vec3>& normals() const { return normals_; }  // unit face normals
  // An edge: its unit direction and the outward normals of its two faces (for a triangle, both
  // zero: its Gauss-map arcs are half circles, so every edge pair is tested).
  struct Edge {
    Vec3 dir, n1, n2;
  };
  const std::vector<Edge>& edges() const { return edges_; }
  const std::vector<Plane>& planes() const { return planes_; }  // empty for a triangle
  bool flat() const { return planes_.empty(); }
  const btConvexShape& bullet() const { return *shape_; }

 private:
  void finish();

  Vec3 centre_ = Vec3::Zero();
  std::vector<Vec3> vertices_, normals_;
  std::vector<Edge> edges_;
  std::vector<Plane> planes_;
  std::unique_ptr<btConvexShape> shape_;
};

// What Bullet's GJK (btGjkEpaSolver2::Distance) and, for overlapping shapes, EPA (::Penetration)
// say about the shapes posed at X_WA and X_WB, computed about their midpoint so that single
// precision loses the least.
struct BulletResult {
  enum Status { kFailed, kSeparated, kPenetrating } status = kFailed;
  double distance = 0.0;       // the gap (separated) or minus the depth (penetrating)
  Vec3 axis_W = Vec3::Zero();  // separated: from a's witness point to b's
  Vec3 witness_a = Vec3::Zero(), witness_b = Vec3::Zero();  // world
};
BulletResult bulletGjk(const ExactShape& a, const Iso3& X_WA, const ExactShape& b,
                       const Iso3& X_WB);

// Bullet's signed distance (negative: penetration depth); NaN when Bullet gives no result.
double bulletDistance(const ExactShape& a, const Iso3& X_WA, const ExactShape& b, const Iso3& X_WB);

// The largest separation of the two posed shapes over the separating-axis candidates (positive:
// a gap that large exists along some axis; <= 0: they intersect). Exact in double precision for
// the yes/no question; a lower bound on the distance when positive.
double satSeparation(const ExactShape& a, const Iso3& X_WA, const ExactShape& b, const Iso3& X_WB);

struct ExactCounters {
  long gjk = 0;  // Bullet calls
  long sat = 0;  // band cases decided by the separating-axis test
};

// True when the posed shapes are within `clearance` of each other (kContactTolM: collide).
// Bullet decides outside its band; the separating-axis test inside it.
bool exactWithin(const ExactShape& a, const Iso3& X_WA, const ExactShape& b, const Iso3& X_WB,
                 double clearance = kContactTolM, ExactCounters* counters = nullptr);

}  // namespace props
