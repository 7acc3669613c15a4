#include "twin/cad/face_geometry.h"

#include <BRepAdaptor_Curve.hxx>
#include <BRepLProp_SLProps.hxx>
#include <BRepTools.hxx>
#include <BRep_Tool.hxx>
#include <GCPnts_AbscissaPoint.hxx>
#include <Geom2dAdaptor_Curve.hxx>
#include <Geom2d_Curve.hxx>
#include <Precision.hxx>
#include <Standard_Failure.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <algorithm>
#include <cmath>

namespace props {
namespace {

Vec3 toVec(const gp_Pnt& p) {
  return Vec3(p.X(), p.Y(), p.Z());
}
Vec3 toVec(const gp_Vec& v) {
  return Vec3(v.X(), v.Y(), v.Z());
}
Vec3 toVec(const gp_Dir& v) {
  return Vec3(v.X(), v.Y(), v.Z());
}

}  // namespace

namespace {
double faceV(const TopoDS_Face& face, bool upper) {
  double u1, u2, v1, v2;
  BRepTools::UVBounds(face, u1, u2, v1, v2);
  return upper ? v2 : v1;
}
}  // namespace

TrimPolygon::TrimPolygon(const TopoDS_Face& face, double v1, double v2) : v1_(v1), v2_(v2) {
  // Each edge's p-curve: a line is one chord; any other curve 256 chords, which keeps the polygon
  // within about 1e-6 of the parameter range of real trims (chordError() says how close).
  for (TopExp_Explorer e(face, TopAbs_EDGE); e.More(); e.Next()) {
    const TopoDS_Edge& edge = TopoDS::Edge(e.Current());
    double f = 0, l = 0;
    const Handle(Geom2d_Curve) c = BRep_Tool::CurveOnSurface(edge, face, f, l);
    if (c.IsNull()) continue;
    const int kChords = Geom2dAdaptor_Curve(c).GetType() == GeomAbs_Line ? 1 : 256;
    gp_Pnt2d prev = c->Value(f);
    for (int i = 1; i <= kChords; ++i) {
      const gp_Pnt2d p = c->Value(f + (l - f) * i / kChords);
      const gp_Pnt2d mid = c->Value(f + (l - f) * (i - 0.5) / kChords);
      chord_error_ = std::max(chord_error_, mid.Distance(gp_Pnt2d(0.5 * (prev.XY() + p.XY()))));
      segments_.push_back({{prev.X(), prev.Y()}, {p.X(), p.Y()}});
      prev = p;
    }
  }
  const int bins = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(segments_.size()))));
  bins_.resize(static_cast<std::size_t>(bins));
  for (std::size_t k = 0; k < segments_.size(); ++k) {
    const Segment& s = segments_[k];
    const int b0 = bin(std::min(s.a.v, s.b.v)), b1 = bin(std::max(s.a.v, s.b.v));
    for (int b = b0; b <= b1; ++b)
      bins_[static_cast<std::size_t>(b)].push_back(static_cast<int>(k));
  }
}

int TrimPolygon::bin(double v) const {
  const int n = static_cast<int>(bins_.size());
  const double w = (v - v1_) / std::max(1e-300, v2_ - v1_);
  return std::clamp(static_cast<int>(std::floor(w * n)), 0, n - 1);
}

std::vector<double> TrimPolygon::crossingsAtV(double v) const {
  std::vector<double> x;
  for (int k : bins_[static_cast<std::size_t>(bin(v))]) {
    const Segment& s = segments_[static_cast<std::size_t>(k)];
    // Half-open in v, so a vertex on the line is counted once.
    if ((s.a.v <= v) != (s.b.v <= v)) {
      x.push_back(s.a.u + (v - s.a.v) * (s.b.u - s.a.u) / (s.b.v - s.a.v));
    }
  }
  std::sort(x.begin(), x.end());
  return x;
}

std::vector<double> TrimPolygon::crossingsAtU(double u) const {
  std::vector<double> x;
  for (const Segment& s : segments_) {
    if ((s.a.u <= u) != (s.b.u <= u)) {
      x.push_back(s.a.v + (u - s.a.u) * (s.b.v - s.a.v) / (s.b.u - s.a.u));
    }
  }
  std::sort(x.begin(), x.end());
  return x;
}

bool TrimPolygon::inside(double u, double v) const {
  bool in = false;
  for (int k : bins_[static_cast<std::size_t>(bin(v))]) {
    const Segment& s = segments_[static_cast<std::size_t>(k)];
    if ((s.a.v <= v) != (s.b.v <= v) &&
        u < s.a.u + (v - s.a.v) * (s.b.u - s.a.u) / (s.b.v - s.a.v)) {
      in = !in;
    }
  }
  return in;
}

FaceGeometry::FaceGeometry(const TopoDS_Face& face)
    : face_(face),
      surface_(face, Standard_True),
      trim_(face, faceV(face, false), faceV(face, true)) {
  reversed_ = face.Orientation() == TopAbs_REVERSED;
  BRepTools::UVBounds(face, u1_, u2_, v1_, v2_);
  classifier_ = std::make_unique<BRepTopAdaptor_FClass2d>(face, Precision::PConfusion());
}

Vec3 FaceGeometry::point(double u, double v) const {
  return toVec(surface_.Value(u, v));
}

void FaceGeometry::pointNormal(double u, double v, Vec3& p, Vec3& n) const {
  gp_Pnt P;
  gp_Vec du, dv;
  surface_.D1(u, v, P, du, dv);
  p = toVec(P);
  Vec3 c = toVec(du).cross(toVec(dv));
  const double scale = toVec(du).norm() * toVec(dv).norm();
  if (c.norm() > 1e-10 * scale && scale > 0.0) {
    n = c.normalized();
  } else {
    BRepLProp_SLProps props(surface_, u, v, 2, 1e-12);
    if (props.IsNormalDefined()) {
      n = toVec(props.Normal());
    } else {
      // A pole of the parameterization: the normal of a point a little way into the face.
      const double uc = 0.5 * (u1_ + u2_), vc = 0.5 * (v1_ + v2_);
      const double s = 1e-6;
      surface_.D1(u + s * (uc - u), v + s * (vc - v), P, du, dv);
      n = toVec(du).cross(toVec(dv)).normalized();
    }
  }
  if (reversed_) n = -n;
}

void FaceGeometry::derivatives(double u, double v, SurfaceDerivatives& d) const {
  gp_Pnt P;
  gp_Vec du, dv, duu, dvv, duv;
  surface_.D2(u, v, P, du, dv, duu, dvv, duv);
  d.p = toVec(P);
  d.du = toVec(du);
  d.dv = toVec(dv);
  d.duu = toVec(duu);
  d.duv = toVec(duv);
  d.dvv = toVec(dvv);
}

bool FaceGeometry::inside(double u, double v) const {
  return classifier_->Perform(gp_Pnt2d(u, v)) != TopAbs_OUT;
}

std::vector<Vec3> FaceGeometry::boundaryPoints(double step) const {
  std::vector<Vec3> points;
  for (TopExp_Explorer e(face_, TopAbs_EDGE); e.More(); e.Next()) {
    const TopoDS_Edge& edge = TopoDS::Edge(e.Current());
    if (BRep_Tool::Degenerated(edge)) continue;
    BRepAdaptor_Curve curve(edge);
    double length = 0.0;
    try {
      length = GCPnts_AbscissaPoint::Length(curve);
    } catch (const Standard_Failure&) {
      length = curve.Value(curve.FirstParameter()).Distance(curve.Value(curve.LastParameter()));
    }
    const int n = std::max(2, static_cast<int>(std::ceil(length / step)) + 1);
    for (int i = 0; i < n; ++i) {
      const double t =
          curve.FirstParameter() + (curve.LastParameter() - curve.FirstParameter()) * i / (n - 1);
      points.push_back(toVec(curve.Value(t)));
    }
  }
  return points;
}

}  // namespace props
