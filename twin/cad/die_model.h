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
#include "twin/core/tool_path.h"

namespace props {

struct CadImportOptions {
  double chordal_tol_m = 1e-4;   // BRepMesh_IncrementalMesh linear deflection
  double angular_tol_rad = 0.2;  // and angular deflection
  // The file's own unit is honoured; this is used only where the file states none (STL).
  std::optional<LengthUnit> unit_if_unstated;
};

// Throws InputError naming the file (and, where known, the entity or line) for unreadable,
// truncated or unit-less files and for files without faces.
DieModel importDie(const std::string& path, const CadImportOptions& options = {});

struct ToolPathOptions {
  PathPattern pattern = PathPattern::kZigzag;
  std::vector<int> faces;  // empty: every face
  double step_over_m = 0.005;
  double spacing_m = 0.002;   // largest distance between consecutive polish points
  double chord_tol_m = 1e-5;  // largest distance of the path between points from the surface
  double approach_height_m = 0.02;
  double feed_m_per_s = 0.03;
  double tip_radius_m = 0.01;
  double lead_rad = 0.0, tilt_rad = 0.0;
  // The axis leans at most this far from tilt_axis (0: no limit): turned towards it where the
  // normal (with lead and tilt) leans farther. For a ball tip, which touches wherever its
  // centre stands r along the normal (ToolPathPoint::n_W); see buildTrajectory.
  double max_tilt_rad = 0.0;
  Vec3 tilt_axis = -Vec3::UnitZ();  // the axis of that cone, in the die frame (unit)
  bool order_faces = true;  // false: the faces in the order given, each as planned (for comparison)
};

// Tool paths on the die's exact faces, ordered to shorten air moves, in the die frame: ToolPath
// points carry the tip position p and the tool axis (along -n, n the face's outward normal).
std::vector<ToolPath> planToolPaths(const DieModel& die, const ToolPathOptions& options);

// The step-over that gives `overlap` (0 to 1) between neighbouring passes of a tip of `radius`.
inline double stepOverFor(double radius, double overlap) {
  return 2.0 * radius * (1.0 - overlap);
}

// Grid points on each listed face at most `spacing` apart (evenly in both directions), inside
// the trim, with the outward normals; die frame.
std::vector<SurfaceGridPoint> surfaceGrid(const DieModel& die, double spacing,
                                          const std::vector<int>& faces);

// The scenario's die, imported with the scenario's unit for files that state none.
DieModel importScenarioDie(const Scenario& scenario, const CadImportOptions& options = {});

// The tool-path options a scenario asks for: its process and its tool's tip radius.
ToolPathOptions toolPathOptions(const Scenario& scenario);

// The scenario's tool paths on its die, in the world (cell) frame.
std::vector<ToolPath> planScenarioToolPaths(const Scenario& scenario, const DieModel& die);

}  // namespace props
