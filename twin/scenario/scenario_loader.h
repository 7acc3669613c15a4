#pragma once
// Reads a scenario file (YAML). Units are explicit in the keys (stroke_mm, xyz_m, rpy_deg...);
// paths are relative to the file. Errors name the file, the line and the key and say what was
// expected; an unknown key is an error.

#include <string>

#include "twin/core/scenario.h"

namespace props {

// Throws InputError ("FILE:LINE:COL: key 'a.b': expected ..., got ...").
Scenario loadScenario(const std::string& path);

}  // namespace props
