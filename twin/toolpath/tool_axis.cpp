#include "twin/toolpath/tool_axis.h"

#include <algorithm>
#include <cmath>

namespace props::toolpath {

// The tool axis at a polish point: -n, turned by the lead angle toward the direction of travel
// and by the tilt angle about it.
Vec3 toolAxis(const Vec3& n, const Vec3& travel, double lead, double tilt) {
  Vec3 axis = -n;
  if (lead == 0.0 && tilt == 0.0) return axis;
  Vec3 t = travel - travel.dot(n) * n;
  if (t.norm() < 1e-12) return axis;
  t.normalize();
  const Vec3 side = n.cross(t);
  axis = Eigen::AngleAxisd(tilt, t) * (Eigen::AngleAxisd(lead, side) * axis);
  return axis.normalized();
}

// The axis turned towards `down` (in the plane of the two) where it leans farther than max_tilt.
Vec3 limitTilt(const Vec3& axis, const Vec3& down, double max_tilt) {
  const double tilt = std::acos(std::clamp(axis.dot(down), -1.0, 1.0));
  if (tilt <= max_tilt) return axis;
  Vec3 side = axis - axis.dot(down) * down;
  if (side.norm() < 1e-12) side = down.unitOrthogonal();  // opposite: any plane
  return (std::cos(max_tilt) * down + std::sin(max_tilt) * side.normalized()).normalized();
}

}  // namespace props::toolpath
