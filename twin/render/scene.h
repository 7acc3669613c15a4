#pragma once
// What a frame shows, independent of the graphics API: triangle meshes with a colour and a pose,
// and coloured polylines, in the world frame (metres). The renderer draws a Scene; the cell
// scene (cell_scene.h) builds one from the workcell, the robot, the die and the tool paths.

#include <cstdint>
#include <string>
#include <vector>

#include "twin/core/mesh.h"
#include "twin/core/polyhedron.h"
#include "twin/png/bitmap_font.h"

namespace props {

// A triangle soup with one normal per corner (flat faces): three corners a triangle, in the
// mesh's own frame M.
struct MeshData {
  std::vector<Eigen::Vector3f> positions_M;
  std::vector<Eigen::Vector3f> normals_M;

  std::size_t triangleCount() const { return positions_M.size() / 3; }
  void append(const MeshData& other);
};

// The faces of each convex piece, each fanned from its polygon in the piece's plane: the planes
// are the faces (eq. 1), the vertices on a plane its corners.
MeshData triangulate(const ConvexPolyhedron& piece);
MeshData triangulate(const ConvexUnion& part);
// An indexed mesh as triangles shaded smooth across edges whose faces meet at less than
// `crease_rad` (a corner's normal averages its neighbours' within the crease, area weighted) and
// sharp across the others. 0: flat. Degenerate triangles are dropped.
MeshData triangulate(const TriangleMesh& mesh, double crease_rad = 0.0);

struct SceneMesh {
  std::string name;
  MeshData mesh;
  Rgb8 color = {180, 180, 180};
  Iso3 X_WM = Iso3::Identity();  // where the mesh frame stands; robot links move per frame
};

// A line strip with a colour at each point (segments blend between their ends), drawn `width`
// pixels wide; `on_top` lines ignore depth (a path that must stay visible through the die).
struct ScenePolyline {
  std::string name;
  std::vector<Eigen::Vector3f> points_W;
  std::vector<Rgb8> colors;
  float width_px = 2.0f;
  bool on_top = false;
};

struct Scene {
  std::vector<SceneMesh> meshes;
  std::vector<ScenePolyline> lines;
  Rgb8 background = {236, 239, 243};
  // A number unique to this geometry (not the poses), so a renderer knows when to upload it
  // again: call geometryChanged() after changing meshes or lines.
  std::uint64_t geometry_version = 0;
  void geometryChanged();

  // World bounds of every mesh at its current pose and every line point.
  Eigen::AlignedBox3d bounds() const;
};

}  // namespace props
