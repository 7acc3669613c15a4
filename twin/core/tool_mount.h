#pragma once
// Whether a tool is mounted to leave the flange: the tool axis (the compliance axis, flange frame)
// against the flange's outward direction, the last joint's axis pointing away from the wrist. A
// tool mounted as on another robot's tip frame (KUKA's flange frame has x, not z, out of the
// flange; ROS-Industrial's tool0 has z) stands at right angles to the flange, and nothing else
// would say so: the arm turns its wrist to point the tool as asked.

#include <optional>
#include <string>

#include "twin/core/robot.h"
#include "twin/core/workcell.h"

namespace props {

struct ToolMountCheck {
  double angle_rad = 0.0;             // tool axis to the flange's outward direction
  Vec3 outward_F = Vec3::UnitZ();     // the flange's outward direction, flange frame
  Vec3 axis_F = Vec3::UnitZ();        // the tool axis, flange frame
  Vec3 suggested_rpy = Vec3::Zero();  // tool.mount.rpy that turns the axis onto the outward one
};

// The check, or nothing for a chain without joints. The outward direction is the last joint's
// axis, signed to point from the wrist (the previous joint's axis point, else the last link's
// collision geometry) towards the flange.
std::optional<ToolMountCheck> checkToolMount(const RobotModel& robot, const Tool& tool);

// A warning for a tool whose axis is more than 45 degrees off the outward direction, with the
// mount to use; empty when it is mounted well.
std::string toolMountWarning(const RobotModel& robot, const Tool& tool);

}  // namespace props
