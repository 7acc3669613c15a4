#pragma once
// The layout search's pictures (props layout): the reach map, a top view of where the varied
// body may stand coloured by the best score over yaw at each grid position, and the die's faces
// coloured by the share of their polish points that are free at the chosen placement.

#include <string>

#include "planners/layout.h"
#include "twin/core/die.h"
#include "twin/core/scenario.h"
#include "twin/png/png_writer.h"

namespace props {

// The reach map: each grid position a square coloured red (no point free) through yellow to
// green (every point), the best over its yaws; the table's top, the other parts' footprints and
// the robot's base drawn; the die's box outlined where it is given (blue) and where it is best
// (black). A placement given up early is coloured by the share of the points it marked.
RgbImage reachMap(const LayoutResult& layout, const Scenario& scenario, const DieModel& die,
                  double grid_m);

// The die's faces at the best placement (or the given one), from above and at an angle: each
// planned face coloured by the share of its points free (the reach map's colours), the others
// grey. Throws InputError when this machine cannot render.
RgbImage facesPicture(const LayoutResult& layout, const Scenario& scenario, const DieModel& die,
                      bool best);

}  // namespace props
