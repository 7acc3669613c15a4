#pragma once
// Inside the tool-path planner: the order of the faces.

#include <vector>

#include "twin/toolpath/assemble.h"

namespace props::toolpath {

// Orders the faces (and chooses each one's direction) to shorten the air moves between them:
// nearest neighbour from the face nearest `home`, then 2-opt moves (a reversed run of faces is
// also run backwards, so only its two ends change cost) until none helps.
void orderPlans(std::vector<FacePlan>& plans, const Vec3& home);

}  // namespace props::toolpath
