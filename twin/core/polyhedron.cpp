#include "twin/core/polyhedron.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace props {
namespace {

// Newell's normal of a face loop: robust for non-planar noise and any polygon size.
Vec3 newellNormal(const std::vector<Vec3>& v, const std::vector<int>& face) {
  Vec3 n = Vec3::Zero();
  for (std::size_t i = 0; i < face.size(); ++i) {
    const Vec3& a = v[face[i]];
    const Vec3& b = v[face[(i + 1) % face.size()]];
    n.x() += (a.y() - b.y()) * (a.z() + b.z());
    n.y() += (a.z() - b.z()) * (a.x() + b.x());
    n.z() += (a.x() - b.x()) * (a.y() + b.y());
  }
  return n;
}

// Throws unless the face has at least 3 vertices, each one of the `vertex_count`.
void checkFace(const std::vector<int>& face, std::size_t vertex_count) {
  if (face.size() < 3) throw std::invalid_argument("a face has fewer than 3 vertices");
  for (int i : face) {
    if (i < 0 || static_cast<std::size_t>(i) >= vertex_count) {
      throw std::invalid_argument("a face refers to vertex " + std::to_string(i) + " of " +
                                  std::to_string(vertex_count));
    }
  }
}

// The face's outward plane, through its farthest vertex, its normal from `normal_vertices`; none
// for a degenerate sliver. Throws for a face of kExact that is not planar.
std::optional<Plane> facePlane(const std::vector<Vec3>& vertices,
                               const std::vector<Vec3>& normal_vertices,
                               const std::vector<int>& face, const Vec3& mean, double tol,
                               ConvexPolyhedron::PlaneFit fit) {
  Vec3 n = newellNormal(normal_vertices, face);
  const double area2 = n.norm();
  if (area2 <= tol * tol) return std::nullopt;  // a degenerate sliver adds no plane
  n /= area2;
  // Orient outward: the vertex mean lies inside a convex solid.
  if (n.dot(mean) > n.dot(vertices[face[0]])) n = -n;
  double d = -std::numeric_limits<double>::infinity();
  double low = std::numeric_limits<double>::infinity();
  for (int i : face) {
    d = std::max(d, n.dot(vertices[i]));
    low = std::min(low, n.dot(vertices[i]));
  }
  if (fit == ConvexPolyhedron::PlaneFit::kExact && d - low > 1e3 * tol) {
    throw std::invalid_argument("a face is not planar (its vertices lie " +
                                std::to_string(d - low) + " apart across its plane)");
  }
  return Plane{n, d};
}

// Six times the solid's volume, and its first moment about the vertex mean (times six).
struct SolidMoments {
  double volume6 = 0.0;
  Vec3 moment = Vec3::Zero();
};

// Adds the face's share of the volume and the moment.
void addFan(SolidMoments& solid, const std::vector<Vec3>& vertices, const std::vector<int>& face,
            const Vec3& mean) {
  // Volume and centroid by a fan of tetrahedra from the (interior) vertex mean.
  for (std::size_t i = 1; i + 1 < face.size(); ++i) {
    const Vec3 a = vertices[face[0]] - mean;
    const Vec3 b = vertices[face[i]] - mean;
    const Vec3 c = vertices[face[i + 1]] - mean;
    const double v6 = std::abs(a.dot(b.cross(c)));
    solid.volume6 += v6;
    solid.moment += v6 * (a + b + c) / 4.0;
  }
}

// Moves each plane out to the farthest vertex (kExact: after checking that none lies outside
// beyond rounding); returns the largest move.
double supportPlanes(std::vector<Plane>& planes, const std::vector<Vec3>& vertices,
                     ConvexPolyhedron::PlaneFit fit, double tol) {
  double shift = 0.0;
  for (Plane& p : planes) {
    double worst = p.d;
    for (const Vec3& v : vertices) worst = std::max(worst, p.n.dot(v));
    if (fit == ConvexPolyhedron::PlaneFit::kExact && worst - p.d > 1e3 * tol) {
      throw std::invalid_argument("the faces do not bound a convex solid (a vertex stands " +
                                  std::to_string(worst - p.d) + " outside a face)");
    }
    shift = std::max(shift, worst - p.d);
    p.d = worst;
  }
  return shift;
}

// Normalizes each plane (throwing, naming it, for a zero or non-finite normal); returns the
// largest offset from the origin.
double normalizePlanes(std::vector<Plane>& planes) {
  double scale = 0.0;
  for (std::size_t j = 0; j < planes.size(); ++j) {
    Plane& p = planes[j];
    const double norm = p.n.norm();
    if (!std::isfinite(norm) || !std::isfinite(p.d)) {
      throw std::invalid_argument("plane " + std::to_string(j) + " is not finite");
    }
    if (norm < 1e-12) {
      throw std::invalid_argument("plane " + std::to_string(j) + " has a zero normal");
    }
    p.n /= norm;
    p.d /= norm;
    scale = std::max(scale, std::abs(p.d));
  }
  return scale;
}

// The half-spaces' faces found so far, their bounded corners, and the corners left on the far
// square (which prove the set unbounded); poly and next are the clipping's buffers.
struct HalfSpaceFaces {
  std::vector<Plane> faces;
  std::vector<Vec3> vertices;
  std::vector<Vec3> poly, next;
  Vec3 open_sum = Vec3::Zero();
  int open = 0;
};

// Leaves in h.poly plane i's face: the far square in it, clipped by every other half-space.
void clipFace(HalfSpaceFaces& h, const std::vector<Plane>& planes, std::size_t i, double tol,
              double far) {
  std::vector<Vec3>& poly = h.poly;
  std::vector<Vec3>& next = h.next;
  const Plane& pi = planes[i];
  const Vec3 e1 = pi.n.unitOrthogonal(), e2 = pi.n.cross(e1), o = pi.d * pi.n;
  poly = {o + far * (e1 + e2), o + far * (-e1 + e2), o + far * (-e1 - e2), o + far * (e1 - e2)};
  for (std::size_t j = 0; j < planes.size() && poly.size() >= 3; ++j) {
    if (j == i) continue;
    const Plane& pj = planes[j];
    next.clear();
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const Vec3& a = poly[k];
      const Vec3& b = poly[(k + 1) % poly.size()];
      const double sa = pj.n.dot(a) - pj.d, sb = pj.n.dot(b) - pj.d;
      if (sa <= tol) next.push_back(a);
      if ((sa < -tol && sb > tol) || (sa > tol && sb < -tol)) {
        next.push_back(a + (sa / (sa - sb)) * (b - a));
      }
    }
    poly.swap(next);
  }
}

// True when the polygon has no area to speak of.
bool flat(const std::vector<Vec3>& poly, double tol) {
  // A face of positive area (twice the area of the fan).
  Vec3 area = Vec3::Zero();
  for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
    area += (poly[k] - poly[0]).cross(poly[k + 1] - poly[0]);
  }
  return area.norm() <= tol * tol;
}

// Adds the face's corners: new bounded ones as vertices, those left on the far square as open.
void addCorners(HalfSpaceFaces& h, double far, double tol) {
  for (const Vec3& x : h.poly) {
    if (x.cwiseAbs().maxCoeff() > 0.5 * far) {
      ++h.open;
      h.open_sum += x;
      continue;
    }
    const bool known = std::any_of(h.vertices.begin(), h.vertices.end(),
                                   [&](const Vec3& v) { return (v - x).norm() <= 10 * tol; });
    if (!known) h.vertices.push_back(x);
  }
}

// Throws unless the faces bound a solid: none open, some at all, and not flat.
void checkBounded(const HalfSpaceFaces& h) {
  const std::vector<Vec3>& vertices = h.vertices;
  if (h.open > 0) {
    // The direction the set runs off in, seen from its bounded corners.
    Vec3 inner = Vec3::Zero();
    for (const Vec3& v : vertices) inner += v;
    if (!vertices.empty()) inner /= static_cast<double>(vertices.size());
    Vec3 u = (h.open_sum / h.open - inner).normalized();
    for (int k = 0; k < 3; ++k) u[k] = std::round(u[k] * 1e6) / 1e6 + 0.0;
    throw std::invalid_argument("the half-spaces are unbounded (open towards (" +
                                std::to_string(u.x()) + ", " + std::to_string(u.y()) + ", " +
                                std::to_string(u.z()) + "))");
  }
  if (h.faces.empty()) {
    throw std::invalid_argument("the half-spaces are empty (no point satisfies all of them)");
  }
  if (vertices.size() < 4 || h.faces.size() < 4) {
    throw std::invalid_argument("the half-spaces bound no volume (their intersection is flat, " +
                                std::to_string(vertices.size()) + " vertices)");
  }
}

}  // namespace

ConvexPolyhedron ConvexPolyhedron::fromFaces(std::vector<Vec3> vertices,
                                             const std::vector<std::vector<int>>& faces,
                                             PlaneFit fit,
                                             const std::vector<Vec3>* normal_vertices) {
  if (normal_vertices && normal_vertices->size() != vertices.size()) {
    throw std::invalid_argument("expected as many normal vertices as vertices");
  }
  if (vertices.size() < 4 || faces.size() < 4) {
    throw std::invalid_argument("a convex polyhedron needs at least 4 vertices and 4 faces, got " +
                                std::to_string(vertices.size()) + " and " +
                                std::to_string(faces.size()));
  }
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : vertices) mean += p;
  mean /= static_cast<double>(vertices.size());
  double scale = 0.0;
  for (const Vec3& p : vertices) scale = std::max(scale, (p - mean).norm());
  const double tol = 1e-9 * std::max(scale, 1e-3);

  ConvexPolyhedron out;
  SolidMoments solid;
  for (const auto& face : faces) {
    checkFace(face, vertices.size());
    const std::optional<Plane> plane =
        facePlane(vertices, normal_vertices ? *normal_vertices : vertices, face, mean, tol, fit);
    if (!plane) continue;
    const Vec3 n = plane->n;
    const double d = plane->d;
    addFan(solid, vertices, face, mean);
    const bool duplicate = std::any_of(out.planes_.begin(), out.planes_.end(), [&](const Plane& p) {
      return (p.n - n).norm() < 1e-9 && std::abs(p.d - d) < tol;
    });
    if (!duplicate) out.planes_.push_back({n, d});
  }
  if (out.planes_.size() < 4 || solid.volume6 <= 0.0) {
    throw std::invalid_argument("the faces do not bound a solid of positive volume");
  }
  // Every vertex must lie inside every plane. kExact demands it up to rounding; kSupporting
  // moves each plane out to the farthest vertex, so the planes contain every vertex even when the
  // faces came from a hull computed on quantized coordinates.
  out.plane_shift_ = supportPlanes(out.planes_, vertices, fit, tol);
  out.volume_ = solid.volume6 / 6.0;
  out.centroid_ = mean + solid.moment / solid.volume6;
  out.vertices_ = std::move(vertices);
  return out;
}

ConvexPolyhedron ConvexPolyhedron::fromPlanesAndVertices(std::vector<Plane> planes,
                                                         std::vector<Vec3> vertices) {
  double scale = 0.0;
  for (const Vec3& v : vertices) scale = std::max(scale, v.cwiseAbs().maxCoeff());
  const double tol = 1e-7 * std::max(scale, 1e-3);
  std::vector<std::vector<int>> faces;
  for (const Plane& p : planes) {
    std::vector<int> face;
    Vec3 c = Vec3::Zero();
    for (int i = 0; i < static_cast<int>(vertices.size()); ++i) {
      if (std::abs(p.n.dot(vertices[i]) - p.d) <= tol) {
        face.push_back(i);
        c += vertices[i];
      }
    }
    if (face.size() < 3) continue;
    c /= static_cast<double>(face.size());
    // Order the face's vertices by angle about its normal.
    const Vec3 e1 = (vertices[face[0]] - c).normalized();
    const Vec3 e2 = p.n.cross(e1);
    std::sort(face.begin(), face.end(), [&](int a, int b) {
      const Vec3 da = vertices[a] - c, db = vertices[b] - c;
      return std::atan2(da.dot(e2), da.dot(e1)) < std::atan2(db.dot(e2), db.dot(e1));
    });
    faces.push_back(face);
  }
  ConvexPolyhedron out = fromFaces(std::move(vertices), faces, PlaneFit::kSupporting);
  out.planes_ = std::move(planes);
  return out;
}

ConvexPolyhedron ConvexPolyhedron::fromPlanes(std::vector<Plane> planes) {
  if (planes.size() < 4) {
    throw std::invalid_argument("a bounded convex polyhedron needs at least 4 planes, got " +
                                std::to_string(planes.size()));
  }
  if (planes.size() > kMaxPolyhedronPlanes) {
    throw std::invalid_argument("a convex polyhedron of " + std::to_string(planes.size()) +
                                " planes; the limit is " + std::to_string(kMaxPolyhedronPlanes));
  }
  const double scale = normalizePlanes(planes);
  const double tol = 1e-9 * std::max(scale, 1e-3);
  // Each plane's face: a square far larger than any sensible part, lying in the plane, clipped
  // by every other half-space (Sutherland-Hodgman on a convex polygon: O(planes x face size)).
  // A face corner left on the square proves the set unbounded; no face at all, empty.
  const double far = 1e3 * std::max(scale, 1.0);
  HalfSpaceFaces h;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const Plane& pi = planes[i];
    const bool duplicate = std::any_of(h.faces.begin(), h.faces.end(), [&](const Plane& f) {
      return (f.n - pi.n).norm() < 1e-12 && std::abs(f.d - pi.d) <= tol;
    });
    if (duplicate) continue;
    clipFace(h, planes, i, tol, far);
    if (h.poly.size() < 3) continue;
    if (flat(h.poly, tol)) continue;
    h.faces.push_back(pi);
    addCorners(h, far, tol);
  }
  checkBounded(h);
  try {
    return fromPlanesAndVertices(std::move(h.faces), std::move(h.vertices));
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument("the half-spaces bound no volume (their intersection is flat)");
  }
}

bool ConvexPolyhedron::contains(const Vec3& p, double margin) const {
  for (const Plane& plane : planes_) {
    if (plane.n.dot(p) > plane.d + margin) return false;
  }
  return true;
}

ConvexPolyhedron ConvexPolyhedron::grownToContain(const std::vector<Vec3>& points) const {
  ConvexPolyhedron out = *this;
  for (Plane& p : out.planes_) {
    double worst = p.d;
    for (const Vec3& v : points) worst = std::max(worst, p.n.dot(v));
    out.plane_shift_ = std::max(out.plane_shift_, worst - p.d);
    p.d = worst;
  }
  return out;
}

ConvexPolyhedron ConvexPolyhedron::transformed(const Iso3& X) const {
  ConvexPolyhedron out = *this;
  for (Vec3& v : out.vertices_) v = X * v;
  for (Plane& p : out.planes_) {
    p.n = X.linear() * p.n;
    p.d += p.n.dot(X.translation());
  }
  out.centroid_ = X * centroid_;
  return out;
}

Eigen::AlignedBox3d ConvexPolyhedron::bounds() const {
  Eigen::AlignedBox3d box;
  for (const Vec3& v : vertices_) box.extend(v);
  return box;
}

std::size_t ConvexUnion::planeCount() const {
  std::size_t n = 0;
  for (const auto& piece : pieces) n += piece.planes().size();
  return n;
}

ConvexUnion ConvexUnion::transformed(const Iso3& X) const {
  ConvexUnion out;
  out.pieces.reserve(pieces.size());
  for (const auto& piece : pieces) out.pieces.push_back(piece.transformed(X));
  return out;
}

}  // namespace props
