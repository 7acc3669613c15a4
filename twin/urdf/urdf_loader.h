#pragma once
// Loads a robot from an unmodified URDF file: the chain from a base link to a tip link in ZRP
// form, fixed joints folded, and every link's collision geometry as convex polyhedra.

#include <string>
#include <vector>

#include "twin/core/robot.h"
#include "twin/core/scenario.h"
#include "twin/hull/convex_hull.h"

namespace props {

struct UrdfOptions {
  std::vector<std::string> package_paths;  // searched for package:// URIs, in order
  bool use_ros_package_path = true;        // also search ROS_PACKAGE_PATH
  std::string base_link;                   // empty: the root link
  std::string tip_link;                    // empty: tool0 if present, else the deepest leaf
  double primitive_tolerance_m = 0.001;    // cylinders and spheres (see primitives.h)
  DecompositionOptions decomposition;
};

// Throws InputError naming the file (and the line, where the XML has one) for a file that
// cannot be read, malformed XML, an invalid URDF, a missing or unsupported collision mesh, an
// unknown or ambiguous base or tip link, no chain between them, or an unsupported joint type.
RobotModel loadUrdfRobot(const std::string& path, const UrdfOptions& options = {});

// A scenario's robot options: its package paths, base and tip links.
inline UrdfOptions scenarioUrdfOptions(const Scenario& s) {
  UrdfOptions o;
  o.package_paths = s.cell.robot.package_paths;
  o.base_link = s.cell.robot.base_link;
  o.tip_link = s.cell.robot.tip_link;
  return o;
}

}  // namespace props
