#pragma once
// Tool-path planning on a die's faces seen as surface patches (twin/core/surface_patch.h):
// rasters (zigzag, oneway), contours and spirals clipped to the trim, the fill of what they
// leave, approach, retract and link moves, tool axes and the order of the faces. The CAD adapter
// gives it the faces (dieFacePatches, and planToolPaths(die, options) in twin/cad/die_model.h).

#include <vector>

#include "twin/core/die.h"
#include "twin/core/surface_patch.h"
#include "twin/core/tool_path.h"
#include "twin/toolpath/tool_path_options.h"

namespace props {

// The faces the options ask for (every face of the die when they list none). Throws InputError
// for options out of range (step-over, spacing, tip radius, chord tolerance, feed not positive,
// approach height negative) and for a face out of range.
std::vector<int> plannedFaces(const DieModel& die, const ToolPathOptions& options);

// Tool paths on the planned faces, ordered to shorten air moves, in the die frame. faces[i] is
// the die's face i as a patch (one entry per face of the die; null for faces not planned). A
// surface that fails to evaluate (SurfaceError) is an InputError naming the file and the face.
std::vector<ToolPath> planToolPaths(const DieModel& die,
                                    const std::vector<const SurfacePatch*>& faces,
                                    const ToolPathOptions& options);

// The tool axes of a planned path set again from its points' normals by the options' rules
// (along -n, lead and tilt from the direction of travel, the tilt limit about
// options.tilt_axis; approach and retract points keep the axis of the contact next to them), as
// planToolPaths sets them: for the same points under another cone (the die placed elsewhere).
void setToolAxes(ToolPath& path, const ToolPathOptions& options);

// Grid points on one face (index `face`) at most `spacing` apart (evenly in both directions in
// the gap metric), inside the trim, with the outward normals; appended to grid.
void appendSurfaceGrid(const SurfacePatch& patch, int face, double spacing,
                       std::vector<SurfaceGridPoint>& grid);

}  // namespace props
