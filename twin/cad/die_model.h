#pragma once
// The die from its CAD file (IGES, STEP, STL) through OpenCASCADE: the faces (the polishing
// patches, in TopExp_Explorer order), their exact surfaces for tool paths, and a triangle mesh
// of them for collision checking, physics and display. Metres inside, whatever the file's unit.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "twin/core/die.h"
#include "twin/core/scenario.h"
#include "twin/core/surface_patch.h"
#include "twin/core/tool_path.h"
#include "twin/toolpath/tool_path_options.h"

namespace props {

struct CadImportOptions {
  double chordal_tol_m = 1e-4;   // BRepMesh_IncrementalMesh linear deflection
  double angular_tol_rad = 0.2;  // and angular deflection
  // The file's own unit is honoured; this is used only where the file states none (STL).
  std::optional<LengthUnit> unit_if_unstated;
  // The unit the coordinates are read in, over the one the file states (a part exported in the
  // wrong unit); a warning names both.
  std::optional<LengthUnit> unit_override;
  // The part made this many times larger about the die frame's origin (modelled at another size).
  double scale = 1.0;
  // A STEP or IGES file whose entities do not all come through (a reference to nothing, an
  // entity that fails to load or transfer, fewer faces than the file holds, faces that do not
  // meet) is refused; lenient, it is accepted and DieModel::import_warnings lists what was lost.
  bool lenient = false;
  // STEP and IGES are read, healed and meshed in a child process with these limits, so that a
  // crash, a hang or runaway memory inside OpenCASCADE is an error naming the file.
  double time_limit_s = 300.0;
  double memory_limit_mib = 8192.0;
};

// Throws InputError naming the file (and, where known, the entity or line) for unreadable,
// truncated, damaged or unit-less files, for files without faces and for files on which the
// CAD reader crashes or runs past its limits.
DieModel importDie(const std::string& path, const CadImportOptions& options = {});

// The die's exact faces as surface patches, for planning code: one entry per face of the die,
// built for the listed faces only (null for the others). Throws InputError for a die without
// exact surfaces (STL) and for a face out of range.
std::vector<std::unique_ptr<SurfacePatch>> dieFacePatches(const DieModel& die,
                                                          const std::vector<int>& faces);

// Tool paths on the die's exact faces, ordered to shorten air moves, in the die frame: ToolPath
// points carry the tip position p and the tool axis (along -n, n the face's outward normal).
// The planning itself is twin/toolpath's (plan.h), on the faces as surface patches.
std::vector<ToolPath> planToolPaths(const DieModel& die, const ToolPathOptions& options);

// Grid points on each listed face at most `spacing` apart (evenly in both directions), inside
// the trim, with the outward normals; die frame.
std::vector<SurfaceGridPoint> surfaceGrid(const DieModel& die, double spacing,
                                          const std::vector<int>& faces);

// The scenario's die, imported with the scenario's unit for files that state none.
DieModel importScenarioDie(const Scenario& scenario, const CadImportOptions& options = {});

// The scenario's tool paths on its die, in the world (cell) frame.
std::vector<ToolPath> planScenarioToolPaths(const Scenario& scenario, const DieModel& die);

}  // namespace props
