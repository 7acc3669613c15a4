#pragma once
// The collision stage of `props run`: the trajectory the physics stage follows (the same
// tool-path points, press depth and IK seed), every configuration checked against the cell with
// the hybrid collides(q) (the tool tip's contact with the die excluded) and every joint-space move
// between paths with checkMotion. A collision is a result, written to collisions.json and marked
// in the stage's status; it is never an exception.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "twin/core/mesh.h"
#include "twin/core/robot.h"
#include "twin/core/scenario.h"
#include "twin/core/tool_path.h"

namespace props {

struct CollisionStageResult {
  nlohmann::json report;  // collisions.json
  // "ok" (nothing collides), "failed" (a configuration or a move collides) or "skipped" (the
  // arm can follow none of the paths: there is no trajectory to check).
  std::string status;
  long configurations = 0, colliding_configurations = 0;
  long moves = 0, colliding_moves = 0;
};

// die_mesh_D in the die frame (placed by the scenario's die pose), paths_W in the world frame.
CollisionStageResult checkRunCollisions(const Scenario& s, const RobotModel& robot,
                                        const TriangleMesh& die_mesh_D,
                                        const std::vector<ToolPath>& paths_W);

}  // namespace props
