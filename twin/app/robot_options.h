#pragma once
// The flags that choose a robot from a URDF, shared by the subcommands that load one.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "twin/core/scenario.h"
#include "twin/urdf/urdf_loader.h"

namespace props {

struct RobotFlags {
  std::vector<std::string> package_paths;
  std::string base;
  std::string tip;

  void addTo(CLI::App& command) {
    command.add_option("--package-path", package_paths,
                       "Folder searched for package:// URIs (repeatable; ROS_PACKAGE_PATH too)");
    command.add_option("--base", base, "Base link of the chain (default: the root link)");
    command.add_option("--tip", tip, "Tip link (default: tool0, else the single deepest leaf)");
  }

  UrdfOptions options() const {
    UrdfOptions o;
    o.package_paths = package_paths;
    o.base_link = base;
    o.tip_link = tip;
    return o;
  }
};

// A scenario's robot: the scenario's choices, unless the command line names others.
inline UrdfOptions scenarioRobotOptions(const Scenario& s, const RobotFlags& flags = {}) {
  const UrdfOptions scenario = scenarioUrdfOptions(s);
  UrdfOptions o = flags.options();
  o.package_paths.insert(o.package_paths.end(), scenario.package_paths.begin(),
                         scenario.package_paths.end());
  if (o.base_link.empty()) o.base_link = scenario.base_link;
  if (o.tip_link.empty()) o.tip_link = scenario.tip_link;
  return o;
}

}  // namespace props
