#pragma once
// Inside the CAD adapter: one face's exact surface, its outward normal and its trim, evaluated
// in the die frame (metres).

#include <BRepAdaptor_Surface.hxx>
#include <BRepTopAdaptor_FClass2d.hxx>
#include <TopoDS_Face.hxx>
#include <memory>
#include <vector>

#include "twin/core/geometry.h"
#include "twin/core/surface_patch.h"  // UvPoint

namespace props {

// The trim of a face in its parameter plane: its wires as closed polylines through points of
// their edges' p-curves, with the edges binned by v for fast even-odd classification. Faster
// than OpenCASCADE's classifier by far; FaceGeometry refines its answers near the boundary.
class TrimPolygon {
 public:
  TrimPolygon(const TopoDS_Face& face, double v1, double v2);
  bool inside(double u, double v) const;
  // The sorted crossings of the trim with the line v = const (pairs bound the inside).
  std::vector<double> crossingsAtV(double v) const;
  std::vector<double> crossingsAtU(double u) const;
  // The largest distance, in the parameter plane, of a p-curve from its chord.
  double chordError() const { return chord_error_; }

 private:
  struct Segment {
    UvPoint a, b;
  };
  std::vector<Segment> segments_;
  std::vector<std::vector<int>> bins_;  // segment indices by v bin
  double v1_ = 0, v2_ = 1;
  double chord_error_ = 0.0;
  int bin(double v) const;
};

class FaceGeometry {
 public:
  explicit FaceGeometry(const TopoDS_Face& face);

  const TopoDS_Face& face() const { return face_; }
  // The parameter rectangle that bounds the face's trim.
  double u1() const { return u1_; }
  double u2() const { return u2_; }
  double v1() const { return v1_; }
  double v2() const { return v2_; }

  Vec3 point(double u, double v) const;
  // The point and the unit outward normal (honouring the face's orientation); where the
  // parameterization is singular (a pole) the normal comes from higher derivatives or a point
  // nudged into the face.
  void pointNormal(double u, double v, Vec3& p, Vec3& n) const;
  // The point and its first and second partial derivatives (the surface's own D2).
  void derivatives(double u, double v, SurfaceDerivatives& d) const;
  // Inside the trimmed face or on its boundary (OpenCASCADE's classifier: exact, slow).
  bool inside(double u, double v) const;
  // The same from the trim polygon: fast, exact but within about 1e-9 of the parameter range
  // from the boundary.
  bool insideFast(double u, double v) const { return trim_.inside(u, v); }
  const TrimPolygon& trim() const { return trim_; }

  // Points along the face's boundary edges, at most `step` apart (3D).
  std::vector<Vec3> boundaryPoints(double step) const;

 private:
  TopoDS_Face face_;
  BRepAdaptor_Surface surface_;
  std::unique_ptr<BRepTopAdaptor_FClass2d> classifier_;
  bool reversed_ = false;
  double u1_ = 0, u2_ = 0, v1_ = 0, v2_ = 0;
  TrimPolygon trim_;
};

}  // namespace props
