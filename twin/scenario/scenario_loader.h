#pragma once
// Reads a scenario file (YAML). Units are explicit in the keys (stroke_mm, xyz_m, rpy_deg...);
// paths are relative to the file. Errors name the file, the line and the key and say what was
// expected; an unknown key is an error.

#include <string>
#include <utility>
#include <vector>

#include "twin/core/scenario.h"

namespace props {

// Throws InputError ("FILE:LINE:COL: key 'a.b': expected ..., got ...").
Scenario loadScenario(const std::string& path);

// The scenario file's text with new poses (key "die" or "robot": its `pose:` block set to X, as
// xyz_m and rpy_deg), to be written in out_dir: relative paths (robot.urdf, robot.package_paths,
// die.file) rewritten relative to out_dir so that they still resolve, outputs.dir dropped (a run
// folder is confined to the scenario's own folder). Comments are not kept; `header` (comment
// lines) goes first. Throws InputError naming the file for one that cannot be read.
std::string placedScenarioText(const std::string& path,
                               const std::vector<std::pair<std::string, Iso3>>& poses,
                               const std::string& out_dir, const std::string& header = "");

}  // namespace props
