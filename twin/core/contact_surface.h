#pragma once
// The die's exact surface as the polishing tip meets it in the physics twin: the closest point
// of the die's trimmed faces to a point (the tip's centre), with the face's own outward normal,
// by a Newton projection on each nearby face, warm-started from that face's last foot point. The
// die's triangle mesh only bounds each face (which faces are near); its facets, their seams and
// their normals never reach the contact. Optionally the surface carries a bump (or a dent) of a
// given height: a fault the physics gate must catch (physics.bump).
//
// Not thread safe: each physics world owns one (the warm starts are state).

#include <memory>
#include <vector>

#include "twin/core/die.h"
#include "twin/core/surface_patch.h"

namespace props {

// The closest point of the surface to a query point q.
struct SurfaceFoot {
  int face = -1;
  double u = 0.0, v = 0.0;
  Vec3 p_W = Vec3::Zero();
  Vec3 n_W = Vec3::UnitZ();  // unit normal at p_W, on the query point's side (the outside)
  double distance_m = 0.0;   // (q - p_W) . n_W: the query point's distance
};

// A smooth bump on the surface: height_m (negative: a dent) at the surface point nearest
// centre_W, falling to 0 at radius_m (a raised cosine of the distance from the centre).
struct SurfaceBump {
  Vec3 centre_W = Vec3::Zero();
  double height_m = 0.0;
  double radius_m = 0.0;
};

struct ContactSurfaceStats {
  long queries = 0;      // calls of closest()
  long near_faces = 0;   // faces projected onto
  long found = 0;        // calls that found a foot inside a face's trim
  long cold_starts = 0;  // projections started from the face's sample grid
  long on_edges = 0;     // calls answered from the mesh (no face had a foot inside its trim)
  long newton_steps = 0;
};

class ContactSurface {
 public:
  // faces[f]: the exact surface of die face f in the die frame (null: that face is left out);
  // die_faces give each face's triangles in mesh_D (the die's mesh, die frame); X_WD the die's
  // pose in the world.
  ContactSurface(std::vector<std::unique_ptr<SurfacePatch>> faces, const TriangleMesh& mesh_D,
                 const std::vector<DieFace>& die_faces, const Iso3& X_WD);
  ~ContactSurface();
  ContactSurface(const ContactSurface&) = delete;
  ContactSurface& operator=(const ContactSurface&) = delete;

  void setBump(const SurfaceBump& bump) { bump_ = bump; }

  // The closest point to q_W of the faces that come within reach_m of it: true when one lies
  // inside its face's trim and q_W is at most reach_m outside the surface there. Where none does
  // (the ball on a sharp edge, where faces meet at an angle and the closest point is on the
  // edge), the closest point of those faces' mesh triangles, the normal towards q_W: the edges
  // of the mesh lie on the faces' boundary curves.
  bool closest(const Vec3& q_W, double reach_m, SurfaceFoot& foot);

  const ContactSurfaceStats& stats() const { return stats_; }

 private:
  struct Face;
  std::vector<Face> faces_;
  TriangleMesh mesh_D_;
  Iso3 X_WD_ = Iso3::Identity();
  Iso3 X_DW_ = Iso3::Identity();  // its inverse, once
  SurfaceBump bump_;
  ContactSurfaceStats stats_;
  bool project(Face& face, const Vec3& q_D, double& u, double& v);
};

}  // namespace props
