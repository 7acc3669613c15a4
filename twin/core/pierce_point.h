#pragma once
// The paper's pierce-point collision test (eq. 1-5) between convex polyhedra and their unions,
// and the certain part of its answer that the hybrid checker trusts without an exact check.
//
// For two convex objects O1, O2 with centroids C1, C2, the pierce point X1 is where the segment
// C1C2 leaves O1 (X2 likewise for O2). The paper reports a collision when X1 lies inside O2 grown
// by eps_d (d'_j = d_j + eps_d, eq. 4-5); eps_d bounds the near-miss error
// |X2 - X1| - |P2 - P1| (eq. 3), P1, P2 the closest points.

#include "twin/core/polyhedron.h"

namespace props {

// A convex polytope as flat arrays in one frame: what hot loops test without allocating. The
// centroid must lie in the polytope (inside, or on it for a flat one such as a triangle).
struct ConvexView {
  const Plane* planes = nullptr;
  int plane_count = 0;
  // Redundant planes after the faces (planes[plane_count + k]), which only eq. 4's growth uses:
  // bevels that keep the grown object near its sharp corners. Every other test ignores them.
  int bevel_count = 0;
  const Vec3* vertices = nullptr;
  int vertex_count = 0;
  Vec3 centroid = Vec3::Zero();
  double radius = 0.0;  // of the bounding sphere about the centroid
};

// A view of a polyhedron (computes the bounding radius; the polyhedron must outlive the view).
ConvexView viewOf(const ConvexPolyhedron& O);

struct PiercePoints {
  Vec3 X1 = Vec3::Zero(), X2 = Vec3::Zero();
  // Fractions of C1C2 from C1 to X1 and from C2 to X2; 1 when the other centroid lies inside.
  double t1 = 0.0, t2 = 0.0;
  int face1 = -1, face2 = -1;  // the exit planes; -1 when the other centroid lies inside
  double length = 0.0;         // |C2 - C1|
  // |X2 - X1| when the two stretches of the segment do not overlap, else 0 (eq. 3's first term).
  double gap() const { return t1 + t2 >= 1.0 ? 0.0 : (1.0 - t1 - t2) * length; }
};

PiercePoints piercePoints(const ConvexView& O1, const ConvexView& O2);

// Eq. 4-5: a collision when X1 lies in O2 grown by eps_d, or X2 in O1 grown by eps_d (either
// object may be the grown one), or a centroid lies in the other object.
bool pierceCollide(const ConvexView& O1, const ConvexView& O2, double eps_d);

// The least eps_d at which eq. 4-5 reports the pair (0 when the pierce points already overlap or
// a centroid lies in the other object): X1 must enter O2 grown by it, or X2 enter O1.
double pierceNeededMargin(const ConvexView& O1, const ConvexView& O2);

// Unions (eq. 2): a collision when any pair of members collides.
bool pierceCollide(const ConvexUnion& K1, const ConvexUnion& K2, double eps_d);

// What the pierce points prove. kCollide: a point of the segment C1C2 lies in both objects (up
// to contact_tol, the distance at which objects count as touching). kSeparate: the bounding
// spheres, an exit face of either object or the centroid axis separates them by more than
// contact_tol. kUnsure: the band of doubt, left to an exact check.
enum class PierceVerdict { kSeparate, kCollide, kUnsure };
PierceVerdict pierceScreen(const ConvexView& O1, const ConvexView& O2, double contact_tol);

// The paper's method holds for near-spherical objects, so a part is offered to it as a union of
// chunky members: O cut into equal slices across its longest bounding-box extent (in its own
// frame), as few as bring that extent within max_aspect times the shortest, again and again
// until no member's longest extent exceeds max_aspect times its shortest, or more slices would
// pass max_pieces. The union is exactly O.
ConvexUnion splitToAspect(const ConvexPolyhedron& O, double max_aspect, int max_pieces = 64);

// Separation of the two vertex sets along the unit axis u (positive: a gap), O1 below O2.
double separationAlong(const Vec3& u, const ConvexView& O1, const ConvexView& O2);

}  // namespace props
