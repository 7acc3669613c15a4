#include "twin/core/primitives.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace props {
namespace {

constexpr double kPi = 3.14159265358979323846;

void requirePositive(double value, const char* what) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string(what) + " must be positive and finite, got " +
                                std::to_string(value));
  }
}

// The prism or frustum between two polygons of equal count, both counter-clockwise seen from +z.
ConvexPolyhedron prism(const std::vector<Vec3>& bottom, const std::vector<Vec3>& top,
                       const Iso3& X) {
  const int n = static_cast<int>(bottom.size());
  std::vector<Vec3> v;
  v.reserve(2 * n);
  for (const Vec3& p : bottom) v.push_back(X * p);
  for (const Vec3& p : top) v.push_back(X * p);
  std::vector<std::vector<int>> faces;
  std::vector<int> bottom_face, top_face;
  for (int i = 0; i < n; ++i) {
    bottom_face.push_back(n - 1 - i);
    top_face.push_back(n + i);
    const int j = (i + 1) % n;
    faces.push_back({i, j, n + j, n + i});
  }
  faces.push_back(bottom_face);
  faces.push_back(top_face);
  return ConvexPolyhedron::fromFaces(std::move(v), faces);
}

}  // namespace

ConvexPolyhedron makeBox(const Vec3& size, const Iso3& X) {
  requirePositive(size.x(), "box size x");
  requirePositive(size.y(), "box size y");
  requirePositive(size.z(), "box size z");
  const Vec3 h = size / 2.0;
  const std::vector<Vec3> bottom = {{-h.x(), -h.y(), -h.z()},
                                    {h.x(), -h.y(), -h.z()},
                                    {h.x(), h.y(), -h.z()},
                                    {-h.x(), h.y(), -h.z()}};
  std::vector<Vec3> top = bottom;
  for (Vec3& p : top) p.z() = h.z();
  return prism(bottom, top, X);
}

ConvexPolyhedron makePyramid(double base_x, double base_y, double height, double top_x,
                             double top_y, const Iso3& X) {
  requirePositive(base_x, "pyramid base x");
  requirePositive(base_y, "pyramid base y");
  requirePositive(height, "pyramid height");
  if (top_x < 0.0 || top_y < 0.0 || (top_x > 0.0) != (top_y > 0.0)) {
    throw std::invalid_argument("pyramid top must be 0 x 0 (apex) or positive in both x and y");
  }
  const double bx = base_x / 2.0, by = base_y / 2.0;
  const std::vector<Vec3> bottom = {{-bx, -by, 0.0}, {bx, -by, 0.0}, {bx, by, 0.0}, {-bx, by, 0.0}};
  if (top_x > 0.0) {
    const double tx = top_x / 2.0, ty = top_y / 2.0;
    return prism(bottom,
                 {{-tx, -ty, height}, {tx, -ty, height}, {tx, ty, height}, {-tx, ty, height}}, X);
  }
  std::vector<Vec3> v;
  for (const Vec3& p : bottom) v.push_back(X * p);
  v.push_back(X * Vec3(0.0, 0.0, height));
  return ConvexPolyhedron::fromFaces(std::move(v),
                                     {{3, 2, 1, 0}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}});
}

int circumscribedSides(double radius, double tolerance) {
  requirePositive(radius, "radius");
  requirePositive(tolerance, "tolerance");
  // Corners of a circumscribed n-gon stand at r / cos(pi / n).
  const double half_angle = std::acos(radius / (radius + tolerance));
  // A tolerance far below the radius would need millions of sides (and at 1e-16 of it, infinitely
  // many): refused, naming the finest tolerance allowed.
  constexpr int kMaxSides = 1024;
  if (!(half_angle >= kPi / kMaxSides)) {
    const double finest = radius / std::cos(kPi / kMaxSides) - radius;
    std::ostringstream m;
    m << "tolerance " << tolerance << " m is too fine for radius " << radius
      << " m: it would need more than " << kMaxSides << " sides (the finest is " << finest << " m)";
    throw std::invalid_argument(m.str());
  }
  return std::max(8, static_cast<int>(std::ceil(kPi / half_angle)));
}

ConvexPolyhedron makeCylinder(double radius, double length, double tolerance, const Iso3& X) {
  requirePositive(length, "cylinder length");
  const int n = circumscribedSides(radius, tolerance);
  const double corner = radius / std::cos(kPi / n);
  std::vector<Vec3> bottom, top;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * (i + 0.5) / n;
    bottom.emplace_back(corner * std::cos(a), corner * std::sin(a), -length / 2.0);
    top.emplace_back(corner * std::cos(a), corner * std::sin(a), length / 2.0);
  }
  return prism(bottom, top, X);
}

ConvexPolyhedron makeSphere(double radius, double tolerance, const Iso3& X) {
  requirePositive(radius, "sphere radius");
  requirePositive(tolerance, "tolerance");
  // Latitude-longitude polyhedron: its quads are planar (isosceles trapezoids) and its pole caps
  // are triangle fans. Built on the unit sphere, then scaled so that its nearest face touches the
  // sphere; its vertices then stand 1/h - 1 radii outside. Refine until that is within tolerance.
  for (int lon = 8;; lon += 2) {
    const int lat = lon / 2;
    std::vector<Vec3> v;
    v.emplace_back(0.0, 0.0, -1.0);
    for (int i = 1; i < lat; ++i) {
      const double theta = -kPi / 2.0 + kPi * i / lat;
      for (int j = 0; j < lon; ++j) {
        const double phi = 2.0 * kPi * j / lon;
        v.emplace_back(std::cos(theta) * std::cos(phi), std::cos(theta) * std::sin(phi),
                       std::sin(theta));
      }
    }
    v.emplace_back(0.0, 0.0, 1.0);
    const int north = static_cast<int>(v.size()) - 1;
    auto ring = [&](int i, int j) { return 1 + (i - 1) * lon + (j % lon); };
    std::vector<std::vector<int>> faces;
    for (int j = 0; j < lon; ++j) {
      faces.push_back({0, ring(1, j + 1), ring(1, j)});
      faces.push_back({north, ring(lat - 1, j), ring(lat - 1, j + 1)});
      for (int i = 1; i + 1 < lat; ++i) {
        faces.push_back({ring(i, j), ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j)});
      }
    }
    const ConvexPolyhedron unit = ConvexPolyhedron::fromFaces(v, faces);
    double h = 1.0;
    for (const Plane& p : unit.planes()) h = std::min(h, p.d);
    const double scale = radius / h;
    if (scale - radius <= tolerance || lon >= 256) {
      for (Vec3& p : v) p = X * (scale * p);
      return ConvexPolyhedron::fromFaces(std::move(v), faces);
    }
  }
}

}  // namespace props
