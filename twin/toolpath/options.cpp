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
  // The lean towards the robot: the base's horizontal direction from the die, in the die frame.
  const Iso3 X_DB = scenario.cell.die.X_WD.inverse() * scenario.cell.robot.X_WB;
  Vec3 toward = X_DB.translation();
  toward.z() = 0.0;
  if (toward.norm() > 1e-9 && p.tool_lean_rad != 0.0) {
    o.tilt_axis = (std::cos(p.tool_lean_rad) * -Vec3::UnitZ() +
                   std::sin(p.tool_lean_rad) * toward.normalized())
                      .normalized();
  }
  if (o.max_tilt_rad > 0.0 && scenario.cell.tool.tip_shape != TipShape::kSphere) {
    throw InputError(scenario.file + ": process.max_tool_tilt: a disc tip must stand on the " +
                     "surface normal; only a ball tip may lean");
  }
  return o;
}

}  // namespace props
