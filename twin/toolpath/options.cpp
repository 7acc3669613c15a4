#include <cmath>
#include <iomanip>
#include <sstream>

#include "twin/core/error.h"
#include "twin/toolpath/tool_path_options.h"

namespace props {

OpeningDirection openingDirection(const DieModel& die, const std::vector<int>& faces) {
  std::vector<int> which = faces;
  if (which.empty()) {
    for (const DieFace& f : die.faces) which.push_back(f.index);
  }
  Vec3 sum = Vec3::Zero();
  double area = 0.0;
  const TriangleMesh& m = die.mesh;
  for (int f : which) {
    if (f < 0 || f >= static_cast<int>(die.faces.size())) continue;  // plannedFaces refuses it
    const DieFace& face = die.faces[static_cast<std::size_t>(f)];
    for (int t = face.first_triangle; t < face.first_triangle + face.triangle_count; ++t) {
      if (t < 0 || t >= static_cast<int>(m.triangles.size())) break;
      const Eigen::Vector3i& tri = m.triangles[static_cast<std::size_t>(t)];
      const Vec3 c = (m.vertices[static_cast<std::size_t>(tri[1])] -
                      m.vertices[static_cast<std::size_t>(tri[0])])
                         .cross(m.vertices[static_cast<std::size_t>(tri[2])] -
                                m.vertices[static_cast<std::size_t>(tri[0])]);
      sum += 0.5 * c;
      area += 0.5 * c.norm();
    }
  }
  OpeningDirection out;
  if (area > 0.0 && sum.norm() > 0.0) {
    out.n_D = sum.normalized();
    out.strength = sum.norm() / area;
  }
  return out;
}

ToolPathOptions toolPathOptions(const Scenario& scenario, const DieModel& die) {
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
  std::ostringstream from;
  from << std::setprecision(3);
  Vec3 a_W;  // the cone's axis before the lean, world
  if (p.approach_axis_given) {
    a_W = p.approach_axis_in_world ? p.approach_axis : Vec3(X_WD.linear() * p.approach_axis);
    from << "process.approach_axis";
  } else if (p.max_tool_tilt_rad > 0.0) {  // the faces' opening: only where a cone is asked for
    const OpeningDirection open = openingDirection(die, p.faces);
    if (open.strength >= kMinOpeningStrength) {
      a_W = X_WD.linear() * -open.n_D;
      const Vec3 a_D = -open.n_D;
      from << "against the polished faces' opening, (" << a_D.x() << ", " << a_D.y() << ", "
           << a_D.z() << ") in the die frame";
    } else {
      a_W = X_WD.linear() * -Vec3::UnitZ();
      o.tilt_axis_fallback = true;
      from << "the die's -z: the polished faces open towards no one side (mean normal "
           << open.strength << " of their area)";
    }
  } else {
    a_W = X_WD.linear() * -Vec3::UnitZ();  // no cone: the axis is not used
    from << "the die's -z (no tilt limit)";
  }
  // The lean towards the robot's base, measured in the world: the axis turned by the lean in the
  // plane of the axis and the base's horizontal direction from the die.
  Vec3 toward = scenario.cell.robot.X_WB.translation() - X_WD.translation();
  toward.z() = 0.0;
  toward -= toward.dot(a_W) * a_W;  // its part across the axis
  Vec3 axis_W = a_W;
  if (toward.norm() > 1e-9 && p.tool_lean_rad != 0.0) {
    axis_W = std::cos(p.tool_lean_rad) * a_W + std::sin(p.tool_lean_rad) * toward.normalized();
    from << ", leaned " << p.tool_lean_rad * 180.0 / M_PI << " deg towards the robot";
  }
  o.tilt_axis = (X_WD.linear().transpose() * axis_W).normalized();
  o.tilt_axis_from = from.str();
  if (o.max_tilt_rad > 0.0 && scenario.cell.tool.tip_shape != TipShape::kSphere) {
    throw InputError(scenario.file + ": process.max_tool_tilt: a disc tip must stand on the " +
                     "surface normal; only a ball tip may lean");
  }
  return o;
}

}  // namespace props
