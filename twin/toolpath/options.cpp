#include <cmath>

#include "twin/core/error.h"
#include "twin/toolpath/tool_path_options.h"

namespace props {

ToolPathOptions toolPathOptions(const Scenario& scenario) {
  ToolPathOptions o;
  const ProcessParams& p = scenario.process;
  o.pattern = p.pattern;
  o.faces = p.faces;
  o.step_over_m = p.step_over_m;
  o.spacing_m = p.spacing_m;
  o.approach_height_m = p.approach_height_m;
  o.feed_m_per_s = p.feed_rate_m_per_s;
  o.tip_radius_m = scenario.cell.tool.tip_radius_m;
  o.max_tilt_rad = p.max_tool_tilt_rad;
  const Iso3& X_WD = scenario.cell.die.X_WD;
  if (!p.approach_axis_given) {
    // The die's -z, leaned towards the robot: the base's horizontal direction from the die, in
    // the die frame (what every scenario without approach_axis has had).
    const Iso3 X_DB = X_WD.inverse() * scenario.cell.robot.X_WB;
    Vec3 toward = X_DB.translation();
    toward.z() = 0.0;
    if (toward.norm() > 1e-9 && p.tool_lean_rad != 0.0) {
      o.tilt_axis = (std::cos(p.tool_lean_rad) * -Vec3::UnitZ() +
                     std::sin(p.tool_lean_rad) * toward.normalized())
                        .normalized();
    }
  } else {
    // The axis given, in the world (taken into the die frame) or in the die's; the lean towards
    // the robot's base measured in the world: turned by the lean in the plane of the axis and
    // the base's horizontal direction from the die.
    const Vec3 a_W = p.approach_axis_in_world ? p.approach_axis : X_WD.linear() * p.approach_axis;
    Vec3 toward = scenario.cell.robot.X_WB.translation() - X_WD.translation();
    toward.z() = 0.0;
    toward -= toward.dot(a_W) * a_W;  // its part across the axis
    Vec3 axis_W = a_W;
    if (toward.norm() > 1e-9 && p.tool_lean_rad != 0.0) {
      axis_W = std::cos(p.tool_lean_rad) * a_W + std::sin(p.tool_lean_rad) * toward.normalized();
    }
    o.tilt_axis = (X_WD.linear().transpose() * axis_W).normalized();
  }
  if (o.max_tilt_rad > 0.0 && scenario.cell.tool.tip_shape != TipShape::kSphere) {
    throw InputError(scenario.file + ": process.max_tool_tilt: a disc tip must stand on the " +
                     "surface normal; only a ball tip may lean");
  }
  return o;
}

}  // namespace props
