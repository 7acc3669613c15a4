#pragma once
// What `props` prints and writes: robot and scenario reports (JSON and text), and files written
// whole or not at all.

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

// Writes `content` to a temporary file beside `path`, then renames it over `path`: a reader sees
// the old file or the whole new one. Throws InputError when the folder cannot be written.
void writeFileAtomically(const std::string& path, const std::string& content);

// The current time, UTC, as 20261213T101500Z.
std::string utcStamp();

// A run folder is filled beside its final name and renamed in whole, so a failed run leaves
// nothing: makeStagingFolder creates the hidden folder beside `dir` (and `dir`'s parent);
// publishFolder renames it to `dir` (replacing an empty `dir`), or removes it and throws
// InputError. Both throw InputError when the folders cannot be made.
std::filesystem::path makeStagingFolder(const std::filesystem::path& dir);
void publishFolder(const std::filesystem::path& staging, const std::filesystem::path& dir);
// The same without removing `staging` or throwing when `dir` exists and is not empty (another
// process took the name first): false then.
bool tryPublishFolder(const std::filesystem::path& staging, const std::filesystem::path& dir);

}  // namespace props
