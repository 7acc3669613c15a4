// Tool paths and the surface grid on the die's exact faces: the faces as surface patches
// (face_patch.h) handed to the planner in twin/toolpath, which knows no OpenCASCADE.

#include <iomanip>
#include <memory>
#include <sstream>
#include <string>

#include "twin/cad/cad_shape.h"
#include "twin/cad/die_model.h"
#include "twin/cad/face_patch.h"
#include "twin/core/error.h"
#include "twin/toolpath/plan.h"

namespace props {

namespace {

// Polish points and grid points in one job: beyond this the job is refused before anything is
// allocated (10,000,000 points take gigabytes through the planner and the trajectory).
constexpr double kMaxPoints = 1e7;

// The planned faces' area over `area_per_point` (m^2 a point) must stay within kMaxPoints; else
// an InputError naming the parameters and the size they would make.
void checkWork(const DieModel& die, const std::vector<int>& faces, double area_per_point,
               const std::string& parameters) {
  double area = 0.0;
  for (int f : faces) {
    if (f >= 0 && f < static_cast<int>(die.faces.size())) area += die.faces[f].area_m2;
  }
  const double points = area / area_per_point;
  if (points <= kMaxPoints) return;
  std::ostringstream m;
  m << die.file << ": " << parameters << " would make about " << std::setprecision(2) << points
    << " points on the " << faces.size() << " planned faces (" << std::setprecision(4) << area
    << " m^2); the limit is 10,000,000";
  throw InputError(m.str());
}

}  // namespace

std::vector<SurfaceGridPoint> surfaceGrid(const DieModel& die, double spacing,
                                          const std::vector<int>& faces) {
  if (!die.shape) throw InputError(die.file + ": a surface grid needs an IGES or STEP die");
  if (!(spacing > 0)) throw InputError("surface grid: the spacing must be positive");
  for (int f : faces) {
    if (f < 0 || f >= static_cast<int>(die.faces.size())) {
      throw InputError(die.file + ": face " + std::to_string(f) + " is out of range");
    }
  }
  std::ostringstream what;
  what << "grid spacing " << spacing << " m";
  checkWork(die, faces, spacing * spacing, what.str());
  std::vector<SurfaceGridPoint> grid;
  for (int f : faces) {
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
  if (o.step_over_m > 0.0 && o.spacing_m > 0.0) {
    std::ostringstream what;
    what << "step_over_m " << o.step_over_m << " and spacing_m " << o.spacing_m;
    checkWork(die, plannedFaces(die, o), o.step_over_m * o.spacing_m, what.str());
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
  if (scenario.cell.die.unit_given) o.unit_override = scenario.cell.die.unit;
  o.scale = scenario.cell.die.scale;
  o.lenient = o.lenient || scenario.cell.die.lenient;
  return importDie(scenario.cell.die.cad_file, o);
}

std::vector<ToolPath> planScenarioToolPaths(const Scenario& scenario, const DieModel& die) {
  return toolPathsInWorld(planToolPaths(die, toolPathOptions(scenario, die)),
                          scenario.cell.die.X_WD);
}

}  // namespace props
