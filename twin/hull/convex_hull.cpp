#include "twin/hull/convex_hull.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <HACD/hacdHACD.h>
#include <LinearMath/btConvexHullComputer.h>

namespace props {

ConvexPolyhedron convexHull(const std::vector<Vec3>& points) {
  if (points.size() < 4) {
    throw std::invalid_argument("a convex hull needs at least 4 points, got " +
                                std::to_string(points.size()));
  }
  btConvexHullComputer hull;
  hull.compute(points.data()->data(), sizeof(Vec3), static_cast<int>(points.size()), 0.0, 0.0);
  if (hull.vertices.size() < 4 || hull.faces.size() < 4) {
    throw std::invalid_argument("the points span no volume: their hull is flat");
  }
  // Bullet finds the hull on quantized coordinates; take each hull vertex back from the input.
  // The faces are planar in Bullet's own (rounded) coordinates, which give the normals; the
  // offsets and the vertices come from the exact input.
  std::vector<Vec3> vertices(hull.vertices.size()), rounded(hull.vertices.size());
  for (int i = 0; i < hull.vertices.size(); ++i) {
    vertices[i] = points[hull.original_vertex_index[i]];
    const btVector3& v = hull.vertices[i];
    rounded[i] = Vec3(v.x(), v.y(), v.z());
  }
  std::vector<std::vector<int>> faces;
  faces.reserve(hull.faces.size());
  for (int f = 0; f < hull.faces.size(); ++f) {
    std::vector<int> loop;
    const btConvexHullComputer::Edge* first = &hull.edges[hull.faces[f]];
    const btConvexHullComputer::Edge* e = first;
    do {
      loop.push_back(e->getTargetVertex());
      e = e->getNextEdgeOfFace();
    } while (e != first && loop.size() <= vertices.size());
    faces.push_back(std::move(loop));
  }
  // Points Bullet put inside on rounded coordinates may stand a hair outside exactly.
  return ConvexPolyhedron::fromFaces(std::move(vertices), faces,
                                     ConvexPolyhedron::PlaneFit::kSupporting, &rounded)
      .grownToContain(points);
}

namespace {

ConvexUnion hacdPieces(const TriangleMesh& mesh, const DecompositionOptions& options) {
  std::vector<HACD::Vec3<HACD::Real>> points(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    points[i] =
        HACD::Vec3<HACD::Real>(mesh.vertices[i].x(), mesh.vertices[i].y(), mesh.vertices[i].z());
  }
  std::vector<HACD::Vec3<long>> triangles(mesh.triangles.size());
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    triangles[i] =
        HACD::Vec3<long>(mesh.triangles[i][0], mesh.triangles[i][1], mesh.triangles[i][2]);
  }
  // HACD normalises the mesh so that its bounding-box diagonal spans 2 * scale units and measures
  // concavity in those units.
  constexpr double kScale = 1000.0;
  HACD::HACD hacd;
  hacd.SetPoints(points.data());
  hacd.SetNPoints(points.size());
  hacd.SetTriangles(triangles.data());
  hacd.SetNTriangles(triangles.size());
  hacd.SetScaleFactor(kScale);
  hacd.SetCompacityWeight(0.1);
  hacd.SetVolumeWeight(0.0);
  hacd.SetNVerticesPerCH(64);
  hacd.SetAddExtraDistPoints(true);
  hacd.SetAddNeighboursDistPoints(false);
  hacd.SetAddFacesPoints(true);
  hacd.SetNClusters(1);
  hacd.SetConcavity(options.max_concavity_fraction * 2.0 * kScale);
  hacd.Compute();
  if (hacd.GetNClusters() > static_cast<std::size_t>(options.max_pieces)) {
    // Too many pieces within the bound: take the best max_pieces instead.
    hacd.SetNClusters(options.max_pieces);
    hacd.SetConcavity(1e30);
    hacd.Compute();
  }

  ConvexUnion out;
  for (std::size_t c = 0; c < hacd.GetNClusters(); ++c) {
    std::vector<HACD::Vec3<HACD::Real>> ch_points(hacd.GetNPointsCH(c));
    std::vector<HACD::Vec3<long>> ch_triangles(hacd.GetNTrianglesCH(c));
    hacd.GetCH(c, ch_points.data(), ch_triangles.data());
    std::vector<Vec3> pts;
    pts.reserve(ch_points.size());
    for (const auto& p : ch_points) pts.emplace_back(p.X(), p.Y(), p.Z());
    try {
      out.pieces.push_back(convexHull(pts));
    } catch (const std::invalid_argument&) {
      // A flat cluster bounds no volume; its neighbours' hulls cover it.
    }
  }
  return out;
}

}  // namespace

ConvexUnion convexPieces(const TriangleMesh& mesh, const DecompositionOptions& options,
                         ConvexPiecesReport* report) {
  ConvexUnion hull;
  hull.pieces.push_back(convexHull(mesh.vertices));
  ConvexPiecesReport local;
  local.closed = mesh.closed();
  if (local.closed) {
    const double mesh_volume = std::abs(mesh.volume());
    local.concavity = std::max(0.0, 1.0 - mesh_volume / hull.pieces.front().volume());
  }
  if (options.enabled && local.concavity > options.concavity_threshold) {
    ConvexUnion pieces = hacdPieces(mesh, options);
    if (!pieces.empty()) {
      local.decomposed = true;
      hull = std::move(pieces);
    }
  }
  if (report) *report = local;
  return hull;
}

}  // namespace props
