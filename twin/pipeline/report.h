#pragma once
// What `props` prints: robot and scenario reports (JSON and text).

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "twin/core/robot.h"
#include "twin/core/scenario.h"

namespace props {

nlohmann::json poseJson(const Iso3& X);
nlohmann::json robotJson(const RobotModel& robot);
nlohmann::json scenarioJson(const Scenario& scenario, const RobotModel& robot);

std::string robotText(const RobotModel& robot);

}  // namespace props
