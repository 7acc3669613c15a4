#pragma once
// Inside the tool-path planner: the tool axis from lead and tilt, and the tilt limit.

#include "twin/core/geometry.h"

namespace props::toolpath {

// The tool axis at a polish point: -n, turned by the lead angle toward the direction of travel
// and by the tilt angle about it.
Vec3 toolAxis(const Vec3& n, const Vec3& travel, double lead, double tilt);

// The axis turned towards `down` (in the plane of the two) where it leans farther than max_tilt.
Vec3 limitTilt(const Vec3& axis, const Vec3& down, double max_tilt);

}  // namespace props::toolpath
