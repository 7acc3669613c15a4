#pragma once
// Mesh to convex polyhedra: the hull of a point set (Bullet's btConvexHullComputer) and, for a
// mesh far from convex, a union of convex pieces (HACD, from Bullet's extras).

#include <vector>

#include "twin/core/mesh.h"
#include "twin/core/polyhedron.h"

namespace props {

// The convex hull of the points, with vertices taken exactly (double) from the input. Throws
// std::invalid_argument when the points span no volume (flat or fewer than 4).
ConvexPolyhedron convexHull(const std::vector<Vec3>& points);

struct DecompositionOptions {
  bool enabled = true;
  // Decompose only a closed mesh whose concavity 1 - V_mesh / V_hull exceeds this.
  double concavity_threshold = 0.35;
  int max_pieces = 12;
  // HACD's concavity bound, as a fraction of the mesh's bounding-box diagonal.
  double max_concavity_fraction = 0.03;
};

struct ConvexPiecesReport {
  bool closed = false;     // the mesh is a closed 2-manifold once welded
  double concavity = 0.0;  // 1 - V_mesh / V_hull, 0 when the mesh is open
  bool decomposed = false;
};

// One hull, or HACD's pieces when the mesh is closed and too concave for one hull to be honest.
ConvexUnion convexPieces(const TriangleMesh& mesh, const DecompositionOptions& options,
                         ConvexPiecesReport* report = nullptr);

}  // namespace props
