#pragma once
// The default cell as the unit tests share it: scenarios/default.yaml and its robot, loaded as the
// scenario names it (its URDF, base and tip links), so a test follows the scenario when it
// changes.

#include <string>

#include "twin/core/robot.h"
#include "twin/core/scenario.h"
#include "twin/scenario/scenario_loader.h"
#include "twin/urdf/urdf_loader.h"

namespace props {

struct DefaultCell {
  Scenario scenario = loadScenario(std::string(PROPS_SOURCE_DIR) + "/scenarios/default.yaml");
  RobotModel robot = loadUrdfRobot(scenario.cell.robot.urdf_file, scenarioUrdfOptions(scenario));
};

}  // namespace props
