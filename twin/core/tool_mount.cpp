#include "twin/core/tool_mount.h"

#include <cmath>
#include <cstdio>

namespace props {

std::optional<ToolMountCheck> checkToolMount(const RobotModel& robot, const Tool& tool) {
  const KinematicChain& chain = robot.chain;
  if (chain.dof() == 0) return std::nullopt;
  const ZrpJoint& last = chain.joints.back();
  const Vec3 flange_B = chain.X_BT0.translation();
  Vec3 u_B = last.u_B.normalized();
  // From the wrist towards the flange: the previous joint's axis point, else the last link's
  // collision geometry, else the last joint's own point.
  Vec3 from_B = last.b_B;
  if (chain.dof() >= 2) from_B = chain.joints[chain.dof() - 2].b_B;
  double along = u_B.dot(flange_B - from_B);
  if (std::abs(along) < 1e-6) {
    for (const RobotLink& link : robot.links) {
      if (link.moved_by != chain.dof() - 1 || link.collision_L.empty()) continue;
      Eigen::AlignedBox3d box;
      for (const auto& piece : link.collision_L.pieces) box.extend(piece.bounds());
      along = u_B.dot(flange_B - link.X_BL0 * box.center());
      break;
    }
  }
  if (along < 0.0) u_B = -u_B;
  ToolMountCheck c;
  const Mat3 R_BF = chain.X_BT0.linear();
  c.outward_F = R_BF.transpose() * u_B;
  c.axis_F = tool.complianceAxis_F();
  c.angle_rad = std::acos(std::clamp(c.axis_F.dot(c.outward_F), -1.0, 1.0));
  const Mat3 turn = Quat::FromTwoVectors(c.axis_F, c.outward_F).toRotationMatrix();
  c.suggested_rpy = rpyFromRotation(turn * tool.X_FT.linear());
  return c;
}

std::string toolMountWarning(const RobotModel& robot, const Tool& tool) {
  const auto c = checkToolMount(robot, tool);
  constexpr double kLimit = 45.0 * M_PI / 180.0;
  if (!c || c->angle_rad <= kLimit) return "";
  auto deg = [](double a) {
    const double d = std::round(a * 180.0 / M_PI * 1e3) / 1e3;
    return d == 0.0 ? 0.0 : d;  // no -0
  };
  auto clean = [](double v) { return std::abs(v) < 1e-9 ? 0.0 : v; };
  char text[600];
  std::snprintf(text, sizeof text,
                "tool '%s' points %.0f degrees away from the flange's outward direction "
                "(%s's last joint axis, [%.3g, %.3g, %.3g] in %s): its mount is probably written "
                "for another robot's tip frame (KUKA's flange frame has x, not z, out of the "
                "flange; ROS-Industrial's tool0 has z); to point it out of the flange use "
                "tool.mount.rpy_deg: [%g, %g, %g]",
                tool.name.c_str(), c->angle_rad * 180.0 / M_PI, robot.name.c_str(),
                clean(c->outward_F.x()), clean(c->outward_F.y()), clean(c->outward_F.z()),
                robot.chain.tip_link.c_str(), deg(c->suggested_rpy.x()), deg(c->suggested_rpy.y()),
                deg(c->suggested_rpy.z()));
  return text;
}

}  // namespace props
