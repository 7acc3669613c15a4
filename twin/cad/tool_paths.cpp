// Tool paths and the surface grid on the die's exact faces: the faces as surface patches
// (face_patch.h) handed to the planner in twin/toolpath, which knows no OpenCASCADE.

#include <memory>
#include <string>

#include "twin/cad/cad_shape.h"
#include "twin/cad/die_model.h"
#include "twin/cad/face_patch.h"
#include "twin/core/error.h"
#include "twin/toolpath/plan.h"

namespace props {

std::vector<SurfaceGridPoint> surfaceGrid(const DieModel& die, double spacing,
                                          const std::vector<int>& faces) {
  if (!die.shape) throw InputError(die.file + ": a surface grid needs an IGES or STEP die");
  if (!(spacing > 0)) throw InputError("surface grid: the spacing must be positive");
  std::vector<SurfaceGridPoint> grid;
  for (int f : faces) {
    if (f < 0 || f >= static_cast<int>(die.faces.size())) {
      throw InputError(die.file + ": face " + std::to_string(f) + " is out of range");
    }
    const FacePatch g(die.shape->faces[static_cast<std::size_t>(f)]);
    appendSurfaceGrid(g, f, spacing, grid);
  }
  return grid;
}

std::vector<ToolPath> planToolPaths(const DieModel& die, const ToolPathOptions& o) {
  if (!die.shape) {
    throw InputError(die.file + ": " + die.format +
                     " has no exact surfaces; tool paths need an IGES or STEP die");
  }
  const std::vector<std::unique_ptr<SurfacePatch>> patches =
      dieFacePatches(die, plannedFaces(die, o));
  std::vector<const SurfacePatch*> faces;
  for (const auto& p : patches) faces.push_back(p.get());
  return planToolPaths(die, faces, o);
}

DieModel importScenarioDie(const Scenario& scenario, const CadImportOptions& options) {
  if (scenario.cell.die.cad_file.empty()) {
    throw InputError(scenario.file + ": the scenario names no die file");
  }
  CadImportOptions o = options;
  if (!o.unit_if_unstated) o.unit_if_unstated = scenario.cell.die.unit;
  return importDie(scenario.cell.die.cad_file, o);
}

std::vector<ToolPath> planScenarioToolPaths(const Scenario& scenario, const DieModel& die) {
  return toolPathsInWorld(planToolPaths(die, toolPathOptions(scenario)), scenario.cell.die.X_WD);
}

}  // namespace props
