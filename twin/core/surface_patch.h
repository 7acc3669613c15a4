#pragma once
// A trimmed surface patch, as planning code sees a die face: its parameter rectangle, points and
// outward normals, and its trim, in the die frame (metres). The CAD adapter (twin/cad) gives the
// faces of a DieModel this way; tool-path planning (twin/toolpath) needs nothing else of them.

#include <stdexcept>
#include <vector>

#include "twin/core/geometry.h"

namespace props {

struct UvPoint {
  double u = 0.0, v = 0.0;
};

// A point of a surface and its partial derivatives in u and v.
struct SurfaceDerivatives {
  Vec3 p = Vec3::Zero();
  Vec3 du = Vec3::Zero(), dv = Vec3::Zero();
  Vec3 duu = Vec3::Zero(), duv = Vec3::Zero(), dvv = Vec3::Zero();
};

// A surface could not be evaluated (the adapter's own failure, with its message).
class SurfaceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SurfacePatch {
 public:
  virtual ~SurfacePatch() = default;

  // The parameter rectangle that bounds the trim.
  virtual double u1() const = 0;
  virtual double u2() const = 0;
  virtual double v1() const = 0;
  virtual double v2() const = 0;

  virtual Vec3 point(double u, double v) const = 0;
  // The point and the unit outward normal (honouring the face's orientation).
  virtual void pointNormal(double u, double v, Vec3& p, Vec3& n) const = 0;
  // The point and its first and second partial derivatives (the closest-point projection's
  // Newton steps). By default central differences of point(); adapters override it with the
  // surface's own.
  virtual void derivatives(double u, double v, SurfaceDerivatives& d) const;
  // Inside the trim or on its boundary: exact, slow.
  virtual bool inside(double u, double v) const = 0;
  // The same from a polygon of the trim: fast, exact but within about 1e-9 of the parameter
  // range from the boundary.
  virtual bool insideFast(double u, double v) const = 0;
  // The sorted crossings of that polygon with the line v = const (pairs bound the inside), and
  // with u = const.
  virtual std::vector<double> crossingsAtV(double v) const = 0;
  virtual std::vector<double> crossingsAtU(double u) const = 0;
  // The largest distance, in the parameter plane, of the trim from its polygon.
  virtual double chordError() const = 0;
  // Points along the boundary, at most `step` apart (3D).
  virtual std::vector<Vec3> boundaryPoints(double step) const = 0;
};

}  // namespace props
