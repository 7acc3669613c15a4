#include "twin/render/scene.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace props {
namespace {

// Monotone-chain convex hull of 2D points, counter-clockwise, indices into `pts`.
std::vector<int> hull2d(const std::vector<Eigen::Vector2d>& pts) {
  std::vector<int> order(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return pts[a].x() < pts[b].x() || (pts[a].x() == pts[b].x() && pts[a].y() < pts[b].y());
  });
  auto cross = [&](int o, int a, int b) {
    const Eigen::Vector2d u = pts[a] - pts[o], v = pts[b] - pts[o];
    return u.x() * v.y() - u.y() * v.x();
  };
  std::vector<int> h(2 * order.size());
  std::size_t k = 0;
  for (int i : order) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], i) <= 0) --k;
    h[k++] = i;
  }
  for (std::size_t j = order.size() - 1, t = k + 1; j-- > 0;) {
    const int i = order[j];
    while (k >= t && cross(h[k - 2], h[k - 1], i) <= 0) --k;
    h[k++] = i;
  }
  h.resize(k > 1 ? k - 1 : k);
  return h;
}

void addTriangle(MeshData& out, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& n) {
  const Eigen::Vector3f nf = n.cast<float>();
  out.positions_M.push_back(a.cast<float>());
  out.positions_M.push_back(b.cast<float>());
  out.positions_M.push_back(c.cast<float>());
  for (int i = 0; i < 3; ++i) out.normals_M.push_back(nf);
}

}  // namespace

void MeshData::append(const MeshData& other) {
  positions_M.insert(positions_M.end(), other.positions_M.begin(), other.positions_M.end());
  normals_M.insert(normals_M.end(), other.normals_M.begin(), other.normals_M.end());
}

MeshData triangulate(const ConvexPolyhedron& piece) {
  MeshData out;
  const auto& v = piece.vertices();
  if (v.empty()) return out;
  double scale = 0.0;
  for (const Vec3& p : v) scale = std::max(scale, (p - piece.centroid()).norm());
  // Hull planes may stand off their vertices by the hull's rounding (planeShift).
  const double tol = 1e-7 * std::max(scale, 1e-3) + 2.0 * piece.planeShift();
  std::vector<Vec3> corners;
  std::vector<Eigen::Vector2d> uv;
  for (const Plane& plane : piece.planes()) {
    corners.clear();
    for (const Vec3& p : v) {
      if (std::abs(plane.n.dot(p) - plane.d) <= tol) corners.push_back(p);
    }
    if (corners.size() < 3) continue;
    // A right-handed basis (e1, e2, n) of the plane: counter-clockwise in (e1, e2) is outward.
    const Vec3 e1 = plane.n.unitOrthogonal();
    const Vec3 e2 = plane.n.cross(e1);
    uv.resize(corners.size());
    for (std::size_t i = 0; i < corners.size(); ++i)
      uv[i] = {e1.dot(corners[i]), e2.dot(corners[i])};
    const std::vector<int> loop = hull2d(uv);
    for (std::size_t i = 1; i + 1 < loop.size(); ++i) {
      addTriangle(out, corners[loop[0]], corners[loop[i]], corners[loop[i + 1]], plane.n);
    }
  }
  return out;
}

MeshData triangulate(const ConvexUnion& part) {
  MeshData out;
  for (const ConvexPolyhedron& piece : part.pieces) out.append(triangulate(piece));
  return out;
}

MeshData triangulate(const TriangleMesh& mesh, double crease_rad) {
  // Area-weighted face normals (the cross product's length is twice the area).
  const std::size_t n = mesh.triangles.size();
  std::vector<Vec3> area_n(n);
  std::vector<std::vector<int>> around(mesh.vertices.size());
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    const Vec3& a = mesh.vertices[t[0]];
    area_n[i] = (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a);
    if (crease_rad > 0.0 && area_n[i].norm() > 0.0) {
      for (int k = 0; k < 3; ++k) around[t[k]].push_back(static_cast<int>(i));
    }
  }
  const double cos_crease = std::cos(crease_rad);
  MeshData out;
  out.positions_M.reserve(3 * n);
  out.normals_M.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const double len = area_n[i].norm();
    if (!(len > 0.0)) continue;
    const Vec3 face = area_n[i] / len;
    const Eigen::Vector3i& t = mesh.triangles[i];
    for (int k = 0; k < 3; ++k) {
      Vec3 corner = face;
      if (crease_rad > 0.0) {
        corner = Vec3::Zero();
        for (int j : around[t[k]]) {
          if (area_n[j].normalized().dot(face) >= cos_crease) corner += area_n[j];
        }
        corner.normalize();
      }
      out.positions_M.push_back(mesh.vertices[t[k]].cast<float>());
      out.normals_M.push_back(corner.cast<float>());
    }
  }
  return out;
}

void Scene::geometryChanged() {
  static std::atomic<std::uint64_t> counter{0};
  geometry_version = ++counter;
}

Eigen::AlignedBox3d Scene::bounds() const {
  Eigen::AlignedBox3d box;
  for (const SceneMesh& m : meshes) {
    for (const Eigen::Vector3f& p : m.mesh.positions_M) box.extend(m.X_WM * p.cast<double>());
  }
  for (const ScenePolyline& l : lines) {
    for (const Eigen::Vector3f& p : l.points_W) box.extend(p.cast<double>());
  }
  return box;
}

}  // namespace props
