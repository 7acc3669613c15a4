#include "twin/core/polyhedron.h"

#include <algorithm>
#include <cmath>
#include <limits>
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
  double volume6 = 0.0;
  Vec3 moment = Vec3::Zero();
  for (const auto& face : faces) {
    if (face.size() < 3) throw std::invalid_argument("a face has fewer than 3 vertices");
    for (int i : face) {
      if (i < 0 || static_cast<std::size_t>(i) >= vertices.size()) {
        throw std::invalid_argument("a face refers to vertex " + std::to_string(i) + " of " +
                                    std::to_string(vertices.size()));
      }
    }
    Vec3 n = newellNormal(normal_vertices ? *normal_vertices : vertices, face);
    const double area2 = n.norm();
    if (area2 <= tol * tol) continue;  // a degenerate sliver adds no plane
    n /= area2;
    // Orient outward: the vertex mean lies inside a convex solid.
    if (n.dot(mean) > n.dot(vertices[face[0]])) n = -n;
    double d = -std::numeric_limits<double>::infinity();
    double low = std::numeric_limits<double>::infinity();
    for (int i : face) {
      d = std::max(d, n.dot(vertices[i]));
      low = std::min(low, n.dot(vertices[i]));
    }
    if (fit == PlaneFit::kExact && d - low > 1e3 * tol) {
      throw std::invalid_argument("a face is not planar (its vertices lie " +
                                  std::to_string(d - low) + " apart across its plane)");
    }
    // Volume and centroid by a fan of tetrahedra from the (interior) vertex mean.
    for (std::size_t i = 1; i + 1 < face.size(); ++i) {
      const Vec3 a = vertices[face[0]] - mean;
      const Vec3 b = vertices[face[i]] - mean;
      const Vec3 c = vertices[face[i + 1]] - mean;
      const double v6 = std::abs(a.dot(b.cross(c)));
      volume6 += v6;
      moment += v6 * (a + b + c) / 4.0;
    }
    const bool duplicate = std::any_of(out.planes_.begin(), out.planes_.end(), [&](const Plane& p) {
      return (p.n - n).norm() < 1e-9 && std::abs(p.d - d) < tol;
    });
    if (!duplicate) out.planes_.push_back({n, d});
  }
  if (out.planes_.size() < 4 || volume6 <= 0.0) {
    throw std::invalid_argument("the faces do not bound a solid of positive volume");
  }
  // Every vertex must lie inside every plane. kExact demands it up to rounding; kSupporting
  // moves each plane out to the farthest vertex, so the planes contain every vertex even when the
  // faces came from a hull computed on quantized coordinates.
  for (Plane& p : out.planes_) {
    double worst = p.d;
    for (const Vec3& v : vertices) worst = std::max(worst, p.n.dot(v));
    if (fit == PlaneFit::kExact && worst - p.d > 1e3 * tol) {
      throw std::invalid_argument("the faces do not bound a convex solid (a vertex stands " +
                                  std::to_string(worst - p.d) + " outside a face)");
    }
    out.plane_shift_ = std::max(out.plane_shift_, worst - p.d);
    p.d = worst;
  }
  out.volume_ = volume6 / 6.0;
  out.centroid_ = mean + moment / volume6;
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
  const double tol = 1e-9 * std::max(scale, 1e-3);
  // Each plane's face: a square far larger than any sensible part, lying in the plane, clipped
  // by every other half-space (Sutherland-Hodgman on a convex polygon: O(planes x face size)).
  // A face corner left on the square proves the set unbounded; no face at all, empty.
  const double far = 1e3 * std::max(scale, 1.0);
  std::vector<Plane> faces;
  std::vector<Vec3> vertices;
  std::vector<Vec3> poly, next;
  Vec3 open_sum = Vec3::Zero();
  int open = 0;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const Plane& pi = planes[i];
    const bool duplicate = std::any_of(faces.begin(), faces.end(), [&](const Plane& f) {
      return (f.n - pi.n).norm() < 1e-12 && std::abs(f.d - pi.d) <= tol;
    });
    if (duplicate) continue;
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
    if (poly.size() < 3) continue;
    // A face of positive area (twice the area of the fan).
    Vec3 area = Vec3::Zero();
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      area += (poly[k] - poly[0]).cross(poly[k + 1] - poly[0]);
    }
    if (area.norm() <= tol * tol) continue;
    faces.push_back(pi);
    for (const Vec3& x : poly) {
      if (x.cwiseAbs().maxCoeff() > 0.5 * far) {
        ++open;
        open_sum += x;
        continue;
      }
      const bool known = std::any_of(vertices.begin(), vertices.end(),
                                     [&](const Vec3& v) { return (v - x).norm() <= 10 * tol; });
      if (!known) vertices.push_back(x);
    }
  }
  if (open > 0) {
    // The direction the set runs off in, seen from its bounded corners.
    Vec3 inner = Vec3::Zero();
    for (const Vec3& v : vertices) inner += v;
    if (!vertices.empty()) inner /= static_cast<double>(vertices.size());
    Vec3 u = (open_sum / open - inner).normalized();
    for (int k = 0; k < 3; ++k) u[k] = std::round(u[k] * 1e6) / 1e6 + 0.0;
    throw std::invalid_argument("the half-spaces are unbounded (open towards (" +
                                std::to_string(u.x()) + ", " + std::to_string(u.y()) + ", " +
                                std::to_string(u.z()) + "))");
  }
  if (faces.empty()) {
    throw std::invalid_argument("the half-spaces are empty (no point satisfies all of them)");
  }
  if (vertices.size() < 4 || faces.size() < 4) {
    throw std::invalid_argument("the half-spaces bound no volume (their intersection is flat, " +
                                std::to_string(vertices.size()) + " vertices)");
  }
  try {
    return fromPlanesAndVertices(std::move(faces), std::move(vertices));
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
