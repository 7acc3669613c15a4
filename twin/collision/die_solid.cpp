#include "twin/collision/die_solid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <BulletCollision/BroadphaseCollision/btDbvt.h>

namespace props {
namespace {

constexpr int kPrismFaces = 5;   // top, bottom, three edges
constexpr int kPrismPlanes = 8;  // and a bevel at each corner

// Float boxes are padded by this much so that rounding never drops a candidate (as the cell's).
constexpr double kBoxPadM = 1e-5;

btDbvtVolume paddedVolume(const Eigen::AlignedBox3d& box) {
  const Vec3 pad =
      Vec3::Constant(kBoxPadM) + 1e-7 * box.min().cwiseAbs().cwiseMax(box.max().cwiseAbs());
  const Vec3 lo = box.min() - pad, hi = box.max() + pad;
  return btDbvtVolume::FromMM(
      btVector3(static_cast<btScalar>(lo.x()), static_cast<btScalar>(lo.y()),
                static_cast<btScalar>(lo.z())),
      btVector3(static_cast<btScalar>(hi.x()), static_cast<btScalar>(hi.y()),
                static_cast<btScalar>(hi.z())));
}

// Whether the segment p + t u, 0 <= t <= t_max, meets the box (slab test).
bool rayMeetsBox(const btDbvtVolume& v, const Vec3& p, const Vec3& u, double t_max) {
  double t0 = 0.0, t1 = t_max;
  for (int k = 0; k < 3; ++k) {
    const double lo = v.Mins()[k], hi = v.Maxs()[k];
    if (std::abs(u[k]) < 1e-300) {
      if (p[k] < lo || p[k] > hi) return false;
      continue;
    }
    double a = (lo - p[k]) / u[k], b = (hi - p[k]) / u[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}

// Where the ray p + t u crosses the triangle abc (Moller-Trumbore), or -1 when it does not.
double rayTriangle(const Vec3& p, const Vec3& u, const Vec3* abc) {
  const Vec3 e1 = abc[1] - abc[0], e2 = abc[2] - abc[0];
  const Vec3 h = u.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-300) return -1.0;
  const Vec3 s = p - abc[0];
  const double bu = s.dot(h) / det;
  if (bu < 0.0 || bu > 1.0) return -1.0;
  const Vec3 q = s.cross(e1);
  const double bv = u.dot(q) / det;
  if (bv < 0.0 || bu + bv > 1.0) return -1.0;
  return e2.dot(q) / det;
}

// Long triangles halved across their longest edge until no edge exceeds max_edge (0: as given);
// triangles without area are dropped (nothing to hit). Appends 3 vertices per triangle.
void subdivide(const Vec3& a, const Vec3& b, const Vec3& c, double max_edge,
               std::vector<Vec3>& out) {
  std::vector<std::array<Vec3, 3>> todo = {{a, b, c}};
  while (!todo.empty()) {
    const std::array<Vec3, 3> t = todo.back();
    todo.pop_back();
    if ((t[1] - t[0]).cross(t[2] - t[0]).norm() < 1e-14) continue;
    int longest = 0;
    double edge = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double e = (t[(k + 1) % 3] - t[k]).norm();
      if (e > edge) {
        edge = e;
        longest = k;
      }
    }
    if (max_edge > 0.0 && edge > max_edge) {
      const Vec3& p = t[longest];
      const Vec3& q = t[(longest + 1) % 3];
      const Vec3& o = t[(longest + 2) % 3];
      const Vec3 m = 0.5 * (p + q);
      todo.push_back({p, m, o});
      todo.push_back({m, q, o});
      continue;
    }
    out.insert(out.end(), t.begin(), t.end());
  }
}

// The prism over the outward-wound triangle abc, `depth` along its inward normal (0: the flat
// triangle): its top and bottom planes, the three edge planes, then a bevel at each corner (the
// plane through the corner's edge across the bisector of the two edge planes' normals). The
// bevels are redundant: they touch the prism along its corner edges only. They keep the prism
// grown by eps_d (eq. 4: every plane moved out by eps_d) within about 1.4 eps_d of the prism;
// without them a sliver's sharp corner grows by eps_d / sin(angle / 2), 11 eps_d at 10 degrees.
void prismPlanes(const Vec3* abc, double depth, Plane* out) {
  const Vec3 n = (abc[1] - abc[0]).cross(abc[2] - abc[0]).normalized();
  out[0] = {n, n.dot(abc[0])};
  out[1] = {-n, -n.dot(abc[0]) + depth};
  for (int i = 0; i < 3; ++i) {
    const Vec3 m = (abc[(i + 1) % 3] - abc[i]).cross(n).normalized();  // outward: wound about n
    out[2 + i] = {m, m.dot(abc[i])};
  }
  for (int k = 0; k < 3; ++k) {
    // Corner k lies on the edge planes of edges k-1 -> k and k -> k+1.
    const Vec3 b = (out[2 + k].n + out[2 + (k + 2) % 3].n).normalized();
    out[kPrismFaces + k] = {b, b.dot(abc[k])};
  }
}

// The mesh's triangles, wound outward (flip: the mesh is wound inward), each halved until no edge
// exceeds max_edge (see subdivide): 3 vertices per triangle.
std::vector<Vec3> outwardTriangles(const TriangleMesh& mesh_W, bool flip, double max_edge) {
  std::vector<Vec3> out;
  for (const Eigen::Vector3i& t : mesh_W.triangles) {
    const Vec3& a = mesh_W.vertices[t[0]];
    const Vec3& b = mesh_W.vertices[t[1]];
    const Vec3& c = mesh_W.vertices[t[2]];
    subdivide(a, flip ? c : b, flip ? b : c, max_edge, out);
  }
  return out;
}

// The n triangles' boxes, for the rays of contains() and of the prisms' depth.
void insertTriangles(btDbvt& tree, const std::vector<Vec3>& triangles, int n) {
  for (int i = 0; i < n; ++i) {
    Eigen::AlignedBox3d box;
    for (int k = 0; k < 3; ++k) box.extend(triangles[3 * i + k]);
    tree.insert(paddedVolume(box), reinterpret_cast<void*>(static_cast<std::intptr_t>(i)));
  }
}

// Member i's box, for the broad phase of the cell's queries.
void insertMember(btDbvt& tree, const ConvexView& v, int i) {
  Eigen::AlignedBox3d box;
  for (int k = 0; k < v.vertex_count; ++k) box.extend(v.vertices[k]);
  tree.insert(paddedVolume(box), reinterpret_cast<void*>(static_cast<std::intptr_t>(i)));
}

// The view the pierce points get of a member: its planes and vertices, the triangle (centroid
// `centre`) h deep along -normal.
ConvexView memberView(Plane* planes, Vec3* vertices, const Vec3& centre, const Vec3& normal,
                      double h) {
  ConvexView v;
  v.planes = planes;
  v.plane_count = kPrismFaces;
  v.bevel_count = kPrismPlanes - kPrismFaces;
  v.vertices = vertices;
  v.vertex_count = h > 0.0 ? 6 : 3;
  v.centroid = centre - 0.5 * h * normal;
  for (int k = 0; k < v.vertex_count; ++k) {
    v.radius = std::max(v.radius, (vertices[k] - v.centroid).norm());
  }
  return v;
}

}  // namespace

DieSolid::DieSolid(const TriangleMesh& mesh_W, const DieSolidOptions& options)
    : triangle_tree_(std::make_unique<btDbvt>()), member_tree_(std::make_unique<btDbvt>()) {
  // A closed mesh (once coincident vertices are welded: CAD faces are meshed one by one) bounds
  // a solid, outward wound when its volume is positive.
  TriangleMesh welded = mesh_W;
  welded.weld();
  const double volume = welded.volume();
  solid_ = !welded.triangles.empty() && welded.closed() && std::abs(volume) > 0.0;
  const bool flip = solid_ && volume < 0.0;
  triangles_ = outwardTriangles(mesh_W, flip, options.max_edge_m);
  const int n = static_cast<int>(triangles_.size() / 3);
  for (const Vec3& v : triangles_) bounds_.extend(v);
  insertTriangles(*triangle_tree_, triangles_, n);
  triangle_tree_->optimizeTopDown();

  // The members: each triangle's prism, as deep as asked where the solid is thicker than that.
  std::vector<const btDbvtNode*> stack;
  planes_.resize(kPrismPlanes * static_cast<std::size_t>(n));
  vertices_.resize(6 * static_cast<std::size_t>(n));
  depth_.assign(n, 0.0);
  exact_.reserve(n);
  for (int i = 0; i < n; ++i) {
    const Vec3* abc = &triangles_[3 * i];
    const Vec3 normal = (abc[1] - abc[0]).cross(abc[2] - abc[0]).normalized();
    const Vec3 centre = (abc[0] + abc[1] + abc[2]) / 3.0;
    double h = solid_ ? options.shell_depth_m : 0.0;
    if (h > 0.0) {
      // Rays into the solid from just inside the corners and from the centroid.
      double thickness = h / 0.9;
      for (int k = 0; k <= 3; ++k) {
        const Vec3 p = k < 3 ? Vec3(centre + 0.98 * (abc[k] - centre)) : centre;
        thickness = std::min(thickness, firstHit(p - 1e-9 * normal, -normal, thickness, i, stack));
      }
      h = std::min(h, 0.9 * thickness);
    }
    Plane* planes = &planes_[kPrismPlanes * i];
    Vec3* vertices = &vertices_[6 * i];
    prismPlanes(abc, h, planes);
    for (int k = 0; k < 3; ++k) {
      vertices[k] = abc[k];
      vertices[3 + k] = abc[k] - h * normal;
    }
    if (h > 0.0) {
      try {
        exact_.emplace_back(ConvexPolyhedron::fromPlanesAndVertices(
            std::vector<Plane>(planes, planes + kPrismFaces),
            std::vector<Vec3>(vertices, vertices + 6)));
        depth_[i] = h;
      } catch (const std::invalid_argument&) {
        h = 0.0;  // a sliver too thin to bound a prism in double precision: a flat triangle
        prismPlanes(abc, 0.0, planes);
      }
    }
    if (h == 0.0) exact_.emplace_back(abc[0], abc[1], abc[2]);
    const ConvexView v = memberView(planes, vertices, centre, normal, h);
    views_.push_back(v);
    insertMember(*member_tree_, v, i);
  }
  member_tree_->optimizeTopDown();
}

DieSolid::~DieSolid() {
  triangle_tree_->clear();
  member_tree_->clear();
}

template <class Visit>
void DieSolid::walkRay(const Vec3& p, const Vec3& u, double t_max,
                       std::vector<const btDbvtNode*>& stack, Visit&& visit) const {
  stack.clear();
  if (triangle_tree_->m_root) stack.push_back(triangle_tree_->m_root);
  while (!stack.empty()) {
    const btDbvtNode* node = stack.back();
    stack.pop_back();
    if (!rayMeetsBox(node->volume, p, u, t_max)) continue;
    if (node->isinternal()) {
      stack.push_back(node->childs[0]);
      stack.push_back(node->childs[1]);
      continue;
    }
    const int i = static_cast<int>(reinterpret_cast<std::intptr_t>(node->data));
    const double t = rayTriangle(p, u, &triangles_[3 * i]);
    if (t > 0.0 && t <= t_max) visit(i, t);
  }
}

double DieSolid::firstHit(const Vec3& p, const Vec3& u, double t_max, int skip,
                          std::vector<const btDbvtNode*>& stack) const {
  double first = t_max;
  walkRay(p, u, t_max, stack, [&](int i, double t) {
    if (i != skip) first = std::min(first, t);
  });
  return first;
}

int DieSolid::crossings(const Vec3& p, const Vec3& u, double t_max,
                        std::vector<const btDbvtNode*>& stack) const {
  int count = 0;
  walkRay(p, u, t_max, stack, [&](int, double) { ++count; });
  return count;
}

bool DieSolid::contains(const Vec3& p_W, std::vector<const btDbvtNode*>& stack) const {
  if (!solid_ || !bounds_.contains(p_W)) return false;
  // Directions along no axis and no simple diagonal, so that the faces of a machined die (axis
  // planes, 45 degree chamfers) are not met edge-on.
  static const std::array<Vec3, 3> kDirections = {Vec3(0.2672612, 0.5345225, 0.8017837),
                                                  Vec3(-0.8164966, 0.3651484, 0.4472136),
                                                  Vec3(0.3015113, -0.7035265, -0.6432240)};
  const double reach = 2.0 * bounds_.sizes().norm();
  int inside = 0;
  for (const Vec3& u : kDirections) inside += crossings(p_W, u.normalized(), reach, stack) % 2;
  return inside >= 2;
}

}  // namespace props
