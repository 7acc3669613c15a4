#pragma once
// Triangle meshes and the STL reader (binary and ASCII). Units are the file's; the caller scales.

#include <string>
#include <vector>

#include "twin/core/geometry.h"

namespace props {

// An indexed triangle mesh. Vertices that coincide are welded by weld().
struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<Eigen::Vector3i> triangles;

  // Merge vertices closer than `tolerance` (bounding-box relative when negative) and drop
  // triangles that collapse; keeps the first vertex of each cluster.
  void weld(double tolerance = -1e-9);

  // True when every edge is shared by exactly two triangles (a closed 2-manifold).
  bool closed() const;

  // Enclosed volume (divergence theorem); meaningful for closed meshes only.
  double volume() const;
};

// The mesh with every vertex moved by X (e.g. a die's mesh from its frame into the world by the
// scenario's die pose X_WD).
TriangleMesh transformedMesh(const TriangleMesh& mesh, const Iso3& X);

// Reads an STL file, binary or ASCII (detected from the content, not the name). Throws
// InputError naming the file and, for ASCII, the line when the file is not valid STL.
TriangleMesh readStl(const std::string& path);

}  // namespace props
