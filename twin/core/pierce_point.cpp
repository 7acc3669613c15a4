#include "twin/core/pierce_point.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace props {
namespace {

// Plane-vertex products up to which the hybrid's screen tries every face and vertex.
constexpr int kSmallWork = 512;

// Where the ray C + t u (t >= 0) leaves O: the smallest t over the planes it runs towards. The
// centroid is inside, so every such t is >= 0 (clamped for a flat O whose centroid is on a face).
double exitFraction(const ConvexView& O, const Vec3& C, const Vec3& u, int& face) {
  double t = std::numeric_limits<double>::infinity();
  face = -1;
  for (int j = 0; j < O.plane_count; ++j) {
    const double nu = O.planes[j].n.dot(u);
    if (nu <= 0.0) continue;
    const double tj = (O.planes[j].d - O.planes[j].n.dot(C)) / nu;
    if (tj < t) {
      t = tj;
      face = j;
    }
  }
  return std::max(t, 0.0);
}

bool containsGrown(const ConvexView& O, const Vec3& p, double eps_d) {
  for (int j = 0; j < O.plane_count; ++j) {
    if (O.planes[j].n.dot(p) > O.planes[j].d + eps_d) return false;
  }
  return true;
}

// Eq. 4-5's test: p in O grown by eps_d, the bevels grown with the faces.
bool containsGrownBevelled(const ConvexView& O, const Vec3& p, double eps_d) {
  const int planes = O.plane_count + O.bevel_count;
  for (int j = 0; j < planes; ++j) {
    if (O.planes[j].n.dot(p) > O.planes[j].d + eps_d) return false;
  }
  return true;
}

// How far p lies beyond O's planes, bevels included (eq. 4's margin that would take it in).
double beyondBevelled(const ConvexView& O, const Vec3& p) {
  double m = -std::numeric_limits<double>::infinity();
  const int planes = O.plane_count + O.bevel_count;
  for (int j = 0; j < planes; ++j) m = std::max(m, O.planes[j].n.dot(p) - O.planes[j].d);
  return m;
}

// Separation of O2 from the half-space n.x <= d (positive: every vertex of O2 is beyond it).
double beyondPlane(const Plane& p, const ConvexView& O2) {
  double low = std::numeric_limits<double>::infinity();
  for (int i = 0; i < O2.vertex_count; ++i) low = std::min(low, p.n.dot(O2.vertices[i]));
  return low - p.d;
}

}  // namespace

ConvexView viewOf(const ConvexPolyhedron& O) {
  ConvexView v;
  v.planes = O.planes().data();
  v.plane_count = static_cast<int>(O.planes().size());
  v.vertices = O.vertices().data();
  v.vertex_count = static_cast<int>(O.vertices().size());
  v.centroid = O.centroid();
  for (const Vec3& p : O.vertices()) v.radius = std::max(v.radius, (p - v.centroid).norm());
  return v;
}

PiercePoints piercePoints(const ConvexView& O1, const ConvexView& O2) {
  PiercePoints r;
  const Vec3 u = O2.centroid - O1.centroid;
  r.length = u.norm();
  r.t1 = std::min(exitFraction(O1, O1.centroid, u, r.face1), 1.0);
  r.t2 = std::min(exitFraction(O2, O2.centroid, -u, r.face2), 1.0);
  if (r.t1 >= 1.0) r.face1 = -1;
  if (r.t2 >= 1.0) r.face2 = -1;
  r.X1 = O1.centroid + r.t1 * u;
  r.X2 = O2.centroid - r.t2 * u;
  return r;
}

bool pierceCollide(const ConvexView& O1, const ConvexView& O2, double eps_d) {
  const PiercePoints p = piercePoints(O1, O2);
  if (p.t1 + p.t2 >= 1.0) return true;  // the stretches overlap (or a centroid is inside)
  return containsGrownBevelled(O2, p.X1, eps_d) || containsGrownBevelled(O1, p.X2, eps_d);
}

double pierceNeededMargin(const ConvexView& O1, const ConvexView& O2) {
  const PiercePoints p = piercePoints(O1, O2);
  if (p.t1 + p.t2 >= 1.0) return 0.0;
  return std::max(0.0, std::min(beyondBevelled(O2, p.X1), beyondBevelled(O1, p.X2)));
}

bool pierceCollide(const ConvexUnion& K1, const ConvexUnion& K2, double eps_d) {
  for (const ConvexPolyhedron& a : K1.pieces) {
    const ConvexView va = viewOf(a);
    for (const ConvexPolyhedron& b : K2.pieces) {
      if (pierceCollide(va, viewOf(b), eps_d)) return true;
    }
  }
  return false;
}

ConvexUnion splitToAspect(const ConvexPolyhedron& O, double max_aspect, int max_pieces) {
  ConvexUnion out;
  std::vector<ConvexPolyhedron> todo = {O};
  while (!todo.empty()) {
    ConvexPolyhedron piece = std::move(todo.back());
    todo.pop_back();
    const Eigen::AlignedBox3d box = piece.bounds();
    Eigen::Index axis;
    const double longest = box.sizes().maxCoeff(&axis);
    const double shortest = box.sizes().minCoeff();
    // Equal slices across the longest extent, as few as reach the aspect: halving would
    // overshoot (a 0.9 m board 0.05 m thick at aspect 2 becomes 16 slices, not 9).
    const int slices = static_cast<int>(std::ceil(longest / (max_aspect * shortest) - 1e-9));
    const int pending = static_cast<int>(out.pieces.size() + todo.size()) + slices;
    if (slices <= 1 || pending > max_pieces) {
      out.pieces.push_back(std::move(piece));
      continue;
    }
    const double low = box.min()[axis], width = longest / slices;
    std::vector<ConvexPolyhedron> cut;
    try {
      for (int k = 0; k < slices; ++k) {
        std::vector<Plane> planes = piece.planes();
        if (k > 0) planes.push_back({-Vec3::Unit(axis), -(low + k * width)});
        if (k + 1 < slices) planes.push_back({Vec3::Unit(axis), low + (k + 1) * width});
        cut.push_back(ConvexPolyhedron::fromPlanes(std::move(planes)));
      }
    } catch (const std::invalid_argument&) {
      // A slice too thin to bound a volume in double precision: the piece stays whole.
      out.pieces.push_back(std::move(piece));
      continue;
    }
    for (ConvexPolyhedron& c : cut) todo.push_back(std::move(c));
  }
  return out;
}

double separationAlong(const Vec3& u, const ConvexView& O1, const ConvexView& O2) {
  double high1 = -std::numeric_limits<double>::infinity();
  double low2 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < O1.vertex_count; ++i) high1 = std::max(high1, u.dot(O1.vertices[i]));
  for (int i = 0; i < O2.vertex_count; ++i) low2 = std::min(low2, u.dot(O2.vertices[i]));
  return low2 - high1;
}

PierceVerdict pierceScreen(const ConvexView& O1, const ConvexView& O2, double contact_tol) {
  const Vec3 u = O2.centroid - O1.centroid;
  const double length = u.norm();
  // Bounding spheres: the cheapest certain separation.
  if (length > O1.radius + O2.radius + contact_tol) return PierceVerdict::kSeparate;
  const PiercePoints p = piercePoints(O1, O2);
  // X1 (or X2) is a point of both objects, up to the contact tolerance along the segment.
  if (p.gap() <= contact_tol) return PierceVerdict::kCollide;
  // The exit faces are the likeliest separating planes; the centroid axis next.
  if (p.face1 >= 0 && beyondPlane(O1.planes[p.face1], O2) > contact_tol) {
    return PierceVerdict::kSeparate;
  }
  if (p.face2 >= 0 && beyondPlane(O2.planes[p.face2], O1) > contact_tol) {
    return PierceVerdict::kSeparate;
  }
  if (length > 0.0 && separationAlong(u / length, O1, O2) > contact_tol) {
    return PierceVerdict::kSeparate;
  }
  // For small polytopes (a link box against a die triangle), every face plane and every vertex
  // is still cheaper than an exact check: a face plane that separates, or a vertex of one inside
  // the other, settles the pair.
  if (O1.plane_count * O2.vertex_count + O2.plane_count * O1.vertex_count <= kSmallWork) {
    for (int j = 0; j < O1.plane_count; ++j) {
      if (beyondPlane(O1.planes[j], O2) > contact_tol) return PierceVerdict::kSeparate;
    }
    for (int j = 0; j < O2.plane_count; ++j) {
      if (beyondPlane(O2.planes[j], O1) > contact_tol) return PierceVerdict::kSeparate;
    }
    for (int i = 0; i < O2.vertex_count; ++i) {
      if (containsGrown(O1, O2.vertices[i], contact_tol)) return PierceVerdict::kCollide;
    }
    for (int i = 0; i < O1.vertex_count; ++i) {
      if (containsGrown(O2, O1.vertices[i], contact_tol)) return PierceVerdict::kCollide;
    }
  }
  return PierceVerdict::kUnsure;
}

}  // namespace props
