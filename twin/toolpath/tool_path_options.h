#pragma once
// What the tool-path planner is asked for: the pattern, the faces, the spacings and the tool's
// axis rules. Values in metres and radians, die frame.

#include <vector>

#include <string>

#include "twin/core/die.h"
#include "twin/core/geometry.h"
#include "twin/core/scenario.h"

namespace props {

struct ToolPathOptions {
  std::string pattern = ProcessParams{}.pattern;  // a name of the table of patterns (patterns.h)
  std::vector<int> faces;                         // empty: every face
  double step_over_m = 0.005;
  double spacing_m = 0.002;   // largest distance between consecutive polish points
  double chord_tol_m = 1e-5;  // largest distance of the path between points from the surface
  double approach_height_m = 0.02;
  double feed_m_per_s = 0.03;
  double tip_radius_m = 0.01;
  double lead_rad = 0.0, tilt_rad = 0.0;
  // The axis leans at most this far from tilt_axis (0: no limit): turned towards it where the
  // normal (with lead and tilt) leans farther. For a ball tip, which touches wherever its
  // centre stands r along the normal (ToolPathPoint::n_P); see buildTrajectory.
  double max_tilt_rad = 0.0;
  Vec3 tilt_axis = -Vec3::UnitZ();  // the axis of that cone, in the die frame (unit)
  std::string tilt_axis_from;       // where toolPathOptions took it from, in words (for the log)
  // The axis is the die's -z only because the polished faces open towards no one side.
  bool tilt_axis_fallback = false;
  bool order_faces = true;  // false: the faces in the order given, each as planned (for comparison)
};

// The step-over that gives `overlap` (0 to 1) between neighbouring passes of a tip of `radius`.
inline double stepOverFor(double radius, double overlap) {
  return 2.0 * radius * (1.0 - overlap);
}

// What the polished faces open towards: the area-weighted mean of their outward normals (die
// frame, from the die's outward-wound mesh), and its length over their area (1: one flat face; 0:
// a closed solid, whose normals cancel). `faces` empty: every face.
struct OpeningDirection {
  Vec3 n_D = Vec3::UnitZ();  // unit
  double strength = 0.0;
};
OpeningDirection openingDirection(const DieModel& die, const std::vector<int>& faces);

// Below this strength the faces open towards no one side (a closed solid, a tube) and the tilt
// cone's default axis is the die's -z.
constexpr double kMinOpeningStrength = 0.2;

// The tool-path options a scenario asks for: its process and its tool's tip radius. The tilt
// cone's axis is process.approach_axis when given; else it is against the polished faces'
// opening direction (so it follows the part, however the part was modelled or placed); either is
// then leaned tool_lean towards the robot's base, measured in the world.
ToolPathOptions toolPathOptions(const Scenario& scenario, const DieModel& die);

}  // namespace props
