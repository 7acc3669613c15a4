#pragma once
// What `props` prints and writes: robot and scenario reports (JSON and text), and files written
// whole or not at all.

#include <string>

#include <nlohmann/json.hpp>

#include "twin/core/robot.h"
#include "twin/core/scenario.h"

namespace props {

nlohmann::json poseJson(const Iso3& X);
nlohmann::json robotJson(const RobotModel& robot);
nlohmann::json scenarioJson(const Scenario& scenario, const RobotModel& robot);

std::string robotText(const RobotModel& robot);

// Writes `content` to a temporary file beside `path`, then renames it over `path`: a reader sees
// the old file or the whole new one. Throws InputError when the folder cannot be written.
void writeFileAtomically(const std::string& path, const std::string& content);

}  // namespace props
