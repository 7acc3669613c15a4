#pragma once
// Convex polyhedra in half-space form (paper eq. 1) and parts as unions of them (eq. 2).

#include <string>
#include <vector>

#include "twin/core/geometry.h"

namespace props {

// The half-space n.x <= d, with n a unit outward normal.
struct Plane {
  Vec3 n = Vec3::UnitZ();
  double d = 0.0;
};

// The most planes a polyhedron given by its planes may have: building it is quadratic in them.
constexpr std::size_t kMaxPolyhedronPlanes = 4096;

// O = intersection of {x : n_j.x <= d_j}. Holds both forms, planes and vertices, and the volume
// centroid that the pierce-point test uses as C. Immutable once built.
class ConvexPolyhedron {
 public:
  // kExact: the faces must be planar and convex up to rounding. kSupporting: each plane is moved
  // out to the farthest vertex (for faces found on quantized coordinates, as Bullet's hull does).
  enum class PlaneFit { kExact, kSupporting };

  ConvexPolyhedron() = default;

  // From vertices and faces (each a vertex index loop, any winding): the plane of each face is
  // fitted (Newell's method) and oriented outward; coplanar faces merge into one plane. Throws
  // std::invalid_argument when the faces do not bound a convex solid of positive volume.
  // `normal_vertices`, when given, are the coordinates the faces are planar in (a hull found on
  // rounded coordinates): the normals come from them, the offsets from `vertices`.
  static ConvexPolyhedron fromFaces(std::vector<Vec3> vertices,
                                    const std::vector<std::vector<int>>& faces,
                                    PlaneFit fit = PlaneFit::kExact,
                                    const std::vector<Vec3>* normal_vertices = nullptr);

  // From stored planes and vertices (a round trip): the planes are kept exactly; the faces,
  // volume and centroid are rebuilt from the vertices lying on each plane.
  static ConvexPolyhedron fromPlanesAndVertices(std::vector<Plane> planes,
                                                std::vector<Vec3> vertices);

  // From half-spaces alone (the paper's form, eq. 1): the vertices are enumerated from every
  // triple of planes, redundant planes are dropped and normals are normalized. Throws
  // std::invalid_argument naming the plane for a zero or non-finite normal, and saying so when the
  // half-spaces are unbounded, empty, or bound no volume (flat).
  // At most kMaxPolyhedronPlanes planes (the work grows with their square).
  static ConvexPolyhedron fromPlanes(std::vector<Plane> planes);

  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<Plane>& planes() const { return planes_; }
  const Vec3& centroid() const { return centroid_; }
  double volume() const { return volume_; }
  // How far the farthest plane had to move out to contain every vertex (0 for exact faces).
  double planeShift() const { return plane_shift_; }

  // True when p satisfies n_j.p <= d_j + margin for every plane (eq. 4-5 with margin eps_d).
  bool contains(const Vec3& p, double margin = 0.0) const;

  // The same polyhedron with each plane moved out, where needed, to contain every point (for
  // hulls whose inner points were classified on rounded coordinates). Updates planeShift().
  ConvexPolyhedron grownToContain(const std::vector<Vec3>& points) const;

  // The same solid seen in another frame: X maps this polyhedron's frame into the new one.
  ConvexPolyhedron transformed(const Iso3& X) const;

  // Axis-aligned bounds [min, max] of the vertices.
  Eigen::AlignedBox3d bounds() const;

 private:
  std::vector<Vec3> vertices_;
  std::vector<Plane> planes_;
  Vec3 centroid_ = Vec3::Zero();
  double volume_ = 0.0;
  double plane_shift_ = 0.0;
};

// A part: the union of convex polyhedra (eq. 2), all in the part's own frame.
struct ConvexUnion {
  std::vector<ConvexPolyhedron> pieces;

  bool empty() const { return pieces.empty(); }
  std::size_t planeCount() const;
  ConvexUnion transformed(const Iso3& X) const;
};

}  // namespace props
