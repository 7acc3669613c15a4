#pragma once
// Synthetic dies and tool paths for the physics tests and benchmark: a flat plate on the default
// cell's table and raster passes over it, and the arm's pose pressing at a point.

#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "twin/core/contact_surface.h"
#include "twin/core/ik.h"
#include "twin/core/mesh.h"
#include "twin/core/robot.h"
#include "twin/core/tool_path.h"
#include "twin/core/trajectory.h"
#include "twin/core/workcell.h"

namespace props {

struct Plate {
  TriangleMesh mesh_W;
  Vec3 centre_W = Vec3::Zero();  // on the top face
};

// A flat plate's top face, a grid of n x n squares of `size_m`, at `centre_W`; with `bump_m`
// the face is a cylindrical crown along x (height bump_m at y = 0, 0 at the edges).
inline Plate flatPlate(const Vec3& centre_W = Vec3(1.2, 0.0, 0.80), double size_m = 0.3, int n = 12,
                       double bump_m = 0.0) {
  Plate p;
  p.centre_W = centre_W + bump_m * Vec3::UnitZ();
  const double h = size_m / 2;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const double x = -h + size_m * i / n, y = -h + size_m * j / n;
      p.mesh_W.vertices.push_back(centre_W + Vec3(x, y, bump_m * (1 - (y / h) * (y / h))));
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j, b = a + n + 1;
      p.mesh_W.triangles.emplace_back(a, b, b + 1);
      p.mesh_W.triangles.emplace_back(a, b + 1, a + 1);
    }
  }
  return p;
}

// The plate's exact top face (flatPlate's, crown included) as a surface patch: u, v the offsets
// from the plate's centre along x and y; derivatives by SurfacePatch's central differences.
class PlatePatch final : public SurfacePatch {
 public:
  PlatePatch(const Vec3& centre_W, double size_m, double bump_m)
      : c_(centre_W), h_(size_m / 2), b_(bump_m) {}
  double u1() const override { return -h_; }
  double u2() const override { return h_; }
  double v1() const override { return -h_; }
  double v2() const override { return h_; }
  Vec3 point(double u, double v) const override {
    return c_ + Vec3(u, v, b_ * (1 - (v / h_) * (v / h_)));
  }
  void pointNormal(double u, double v, Vec3& p, Vec3& n) const override {
    p = point(u, v);
    n = Vec3(0, 2 * b_ * v / (h_ * h_), 1).normalized();
  }
  bool inside(double u, double v) const override { return insideFast(u, v); }
  bool insideFast(double u, double v) const override {
    return std::abs(u) <= h_ && std::abs(v) <= h_;
  }
  std::vector<double> crossingsAtV(double) const override { return {-h_, h_}; }
  std::vector<double> crossingsAtU(double) const override { return {-h_, h_}; }
  double chordError() const override { return 0.0; }
  std::vector<Vec3> boundaryPoints(double) const override { return {}; }

 private:
  Vec3 c_;
  double h_, b_;
};

// The plate's exact surface for the tip's contact, placed at X_WD (identity: where the mesh is;
// else moved as a die placed in error would be).
inline std::unique_ptr<ContactSurface> plateSurface(const Plate& plate, double size_m = 0.3,
                                                    double bump_m = 0.0,
                                                    const Iso3& X_WD = Iso3::Identity()) {
  std::vector<std::unique_ptr<SurfacePatch>> faces;
  faces.push_back(
      std::make_unique<PlatePatch>(plate.centre_W - bump_m * Vec3::UnitZ(), size_m, bump_m));
  DieFace face;
  face.triangle_count = static_cast<int>(plate.mesh_W.triangles.size());
  return std::make_unique<ContactSurface>(std::move(faces), plate.mesh_W,
                                          std::vector<DieFace>{face}, X_WD);
}

// Raster passes along x over the plate's centre, 5 mm apart, each with its approach from and
// retract to 20 mm above; pass k is commanded offsets[k] above the face (negative: into it).
inline ToolPath raster(const Plate& plate, int passes, const std::vector<double>& offsets,
                       double feed_m_per_s = 0.03, double length_m = 0.06,
                       double spacing_m = 0.002) {
  ToolPath path;
  path.pattern = "oneway";
  const int n = static_cast<int>(std::lround(length_m / spacing_m));
  for (int k = 0; k < passes; ++k) {
    const double dz = k < static_cast<int>(offsets.size()) ? offsets[k] : 0.0;
    const double y = (k - 0.5 * (passes - 1)) * 0.005;
    auto at = [&](int i, double up, MoveKind kind) {
      ToolPathPoint pt;
      pt.p_P = plate.centre_W + Vec3(-0.5 * length_m + length_m * i / n, y, dz + up);
      pt.axis_P = -Vec3::UnitZ();
      pt.feed_m_per_s = feed_m_per_s;
      pt.kind = kind;
      pt.pass = k;
      return pt;
    };
    path.points.push_back(at(0, 0.02 - dz, MoveKind::kApproach));
    for (int i = 0; i <= n; ++i) path.points.push_back(at(i, 0.0, MoveKind::kPolish));
    path.points.push_back(at(n, 0.02 - dz, MoveKind::kRetract));
  }
  return path;
}

// The arm's joints with the TCP at p_W and the tool axis straight down.
inline Eigen::VectorXd pressPose(const RobotModel& robot, const Workcell& cell, const Vec3& p_W) {
  IkSolver ik(robot.chain);
  const Eigen::VectorXd seed = midRange(robot.chain);
  const Iso3 X_FC = cell.tool.X_FT * cell.tool.X_TC;
  const Mat3 R_ref = (cell.robot.X_WB * forwardKinematics(robot.chain, seed) * X_FC).linear();
  Iso3 X_WC = Iso3::Identity();
  X_WC.linear() = alignAxis(
      R_ref, cell.tool.X_TC.linear().transpose() * cell.tool.compliance.axis_T, -Vec3::UnitZ());
  X_WC.translation() = p_W;
  const IkResult r = ik.solve(cell.robot.X_WB.inverse() * X_WC * X_FC.inverse(), seed, {});
  if (!r.ok) throw std::runtime_error("the press pose is out of reach");
  return r.q;
}

}  // namespace props
