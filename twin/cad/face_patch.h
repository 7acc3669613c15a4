#pragma once
// Inside the CAD adapter: a B-rep face as the core's SurfacePatch, for planning code. A thin
// shell over FaceGeometry that turns OpenCASCADE's failures into SurfaceError.

#include <TopoDS_Face.hxx>
#include <vector>

#include "twin/cad/face_geometry.h"
#include "twin/core/surface_patch.h"

namespace props {

class FacePatch final : public SurfacePatch {
 public:
  explicit FacePatch(const TopoDS_Face& face) : g_(face) {}

  double u1() const override { return g_.u1(); }
  double u2() const override { return g_.u2(); }
  double v1() const override { return g_.v1(); }
  double v2() const override { return g_.v2(); }
  Vec3 point(double u, double v) const override;
  void pointNormal(double u, double v, Vec3& p, Vec3& n) const override;
  void derivatives(double u, double v, SurfaceDerivatives& d) const override;
  bool inside(double u, double v) const override;
  bool insideFast(double u, double v) const override { return g_.insideFast(u, v); }
  std::vector<double> crossingsAtV(double v) const override { return g_.trim().crossingsAtV(v); }
  std::vector<double> crossingsAtU(double u) const override { return g_.trim().crossingsAtU(u); }
  double chordError() const override { return g_.trim().chordError(); }
  std::vector<Vec3> boundaryPoints(double step) const override;

 private:
  FaceGeometry g_;
};

}  // namespace props
