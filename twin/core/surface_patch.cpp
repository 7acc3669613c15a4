#include "twin/core/surface_patch.h"

#include <algorithm>
#include <cmath>

namespace props {

void SurfacePatch::derivatives(double u, double v, SurfaceDerivatives& d) const {
  // Central differences with steps of a 1e-4 share of the parameter range (a surface that is
  // not twice differentiable there gets the differences across it).
  const double hu = 1e-4 * std::max(u2() - u1(), 1e-12);
  const double hv = 1e-4 * std::max(v2() - v1(), 1e-12);
  const Vec3 p = point(u, v);
  const Vec3 pu0 = point(u - hu, v), pu1 = point(u + hu, v);
  const Vec3 pv0 = point(u, v - hv), pv1 = point(u, v + hv);
  d.p = p;
  d.du = (pu1 - pu0) / (2 * hu);
  d.dv = (pv1 - pv0) / (2 * hv);
  d.duu = (pu1 - 2 * p + pu0) / (hu * hu);
  d.dvv = (pv1 - 2 * p + pv0) / (hv * hv);
  d.duv = (point(u + hu, v + hv) - point(u + hu, v - hv) - point(u - hu, v + hv) +
           point(u - hu, v - hv)) /
          (4 * hu * hv);
}

}  // namespace props
