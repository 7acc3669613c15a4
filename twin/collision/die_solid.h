#pragma once
// The die as the collision checks see it. A closed triangle mesh bounds a solid, and the solid is
// offered as a shell of convex prisms: each triangle (halved until no edge exceeds a length)
// extruded along its inward normal, a right prism of 5 faces and 6 vertices (its view adds 3
// redundant corner bevels, so that eq. 4's growth stays near a sliver's corners). A flat triangle
// is the worst case for the pierce points (its centroid lies on its face, so every pierce point is
// on that face); a prism about as deep as it is wide is near-spherical enough for them, and it
// also catches a piece that has sunk into the solid. A piece deeper inside than the shell is
// found by ray parity over the triangles (contains). An open mesh has no inside: it stays a
// surface of flat triangles.

#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "twin/collision/exact_check.h"
#include "twin/core/mesh.h"
#include "twin/core/pierce_point.h"

class btDbvt;
struct btDbvtNode;

namespace props {

struct DieSolidOptions {
  // Triangles are halved across their longest edge until no edge is longer than this (CAD meshes
  // of flat faces are long slivers). 0: triangles as given.
  double max_edge_m = 0.02;
  // The prisms' depth into the solid, cut short where the solid is thinner (0.9 times the
  // distance to the opposite surface along the inward normal at the triangle's corners and
  // centroid). 0, or an open mesh: flat triangles.
  double shell_depth_m = 0.02;
};

class DieSolid {
 public:
  // mesh_W in the world frame; closed meshes are oriented by the sign of their volume.
  DieSolid(const TriangleMesh& mesh_W, const DieSolidOptions& options);
  ~DieSolid();
  DieSolid(const DieSolid&) = delete;
  DieSolid& operator=(const DieSolid&) = delete;

  bool solid() const { return solid_; }
  int memberCount() const { return static_cast<int>(exact_.size()); }
  const ConvexView& view(int i) const { return views_[i]; }
  const ExactShape& shape(int i) const { return exact_[i]; }
  double depth(int i) const { return depth_[i]; }          // 0: a flat triangle
  const btDbvt& members() const { return *member_tree_; }  // leaf data: the member's index
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }

  // True when p lies inside the solid: the parity of the triangles crossed by each of three rays
  // from p, by majority (a ray through an edge may count it twice). Always false for an open die.
  // `stack` is the caller's workspace (no allocation once grown).
  bool contains(const Vec3& p_W, std::vector<const btDbvtNode*>& stack) const;

 private:
  // The first crossing of the ray p + t u (0 < t <= t_max) with a triangle other than `skip`,
  // or t_max when there is none; crossings() counts them all.
  double firstHit(const Vec3& p, const Vec3& u, double t_max, int skip,
                  std::vector<const btDbvtNode*>& stack) const;
  int crossings(const Vec3& p, const Vec3& u, double t_max,
                std::vector<const btDbvtNode*>& stack) const;
  template <class Visit>
  void walkRay(const Vec3& p, const Vec3& u, double t_max, std::vector<const btDbvtNode*>& stack,
               Visit&& visit) const;

  bool solid_ = false;
  Eigen::AlignedBox3d bounds_;
  std::vector<Vec3> triangles_;  // 3 per triangle, wound outward
  std::vector<Plane> planes_;    // 8 per member: 5 faces, 3 corner bevels
  std::vector<Vec3> vertices_;   // 6 per member (3 for a flat triangle)
  std::vector<ConvexView> views_;
  std::vector<ExactShape> exact_;
  std::vector<double> depth_;
  std::unique_ptr<btDbvt> triangle_tree_, member_tree_;
};

}  // namespace props
