#pragma once
// A scenario: one whole job, as a scenario file describes it.

#include <cstdint>
#include <string>
#include <vector>

#include "twin/core/enum_names.h"
#include "twin/core/workcell.h"

namespace props {

struct ProcessParams {
  double feed_rate_m_per_s = 0.03;
  double approach_height_m = 0.02;
  std::string pattern = "zigzag";  // a name of twin/toolpath's table of patterns (patterns.h)
  double step_over_m = 0.005;
  double spacing_m = 0.002;  // largest distance between polish points
  std::vector<int> faces;    // the die faces to polish (empty: every face)
  double force_target_n = 20.0;
  double force_tolerance_n = 5.0;  // the band is target +- tolerance
  // The tool axis leans at most this far from the tilt cone's axis (0: no limit; ball tips only),
  // so that a tool polishing a fillet or a steep wall with the side of its ball stays clear of the
  // pocket and the wrist of its singularity. The cone's axis: process.approach_axis, else against
  // the polished faces' opening (twin/toolpath/options.cpp), leaned by tool_lean_rad.
  double max_tool_tilt_rad = 0.0;
  // The cone's axis leans this far from plumb towards the robot's base: a tool that leans back
  // at the arm stays farther from its forearm's line (the wrist singularity).
  double tool_lean_rad = 0.0;
  // The cone's axis before the lean (process.approach_axis: the way the tool points, from
  // flange to tip), in the world or the die frame; none given: against the polished faces'
  // opening (the die's -z where the faces open towards no one side).
  bool approach_axis_given = false;
  bool approach_axis_in_world = false;
  Vec3 approach_axis = -Vec3::UnitZ();  // unit
};

// The joint-space planner that repairs the moves a straight joint move cannot make (OMPL's).
enum class PlannerKind { kRrtConnect, kBiTrrt, kLazyPrm, kPrm };
template <>
const std::vector<std::pair<PlannerKind, const char*>>& enumNames<PlannerKind>();
const char* toString(PlannerKind kind);

// How the run's one trajectory is made (planners/good_path.h).
struct PlanningParams {
  // true: the good path (points marked, orientations chosen, runs cut around what collides,
  // every move that is not polishing planned); false: the tool paths as planned, joined by the
  // fixed lift-and-move links.
  bool good_path = true;
  PlannerKind planner = PlannerKind::kRrtConnect;
  double time_limit_s = 1.0;  // per repair query
  std::uint32_t seed = 1;
};

// Faults put into the simulated world and not into the plan: what the physics gate must catch
// (a die placed other than the program assumes, a bump or a dent on a face).
struct PhysicsFaults {
  // The die in the simulated world, in the planned die's frame (identity: where planned).
  Iso3 X_D_Dsim = Iso3::Identity();
  bool die_error = false;
  // A bump on the die's surface (a raised cosine; negative height: a dent), centred at the
  // surface point nearest `bump_at_D` (die frame), or at polish point `bump_point` (toolpath.csv's
  // seq) when that is >= 0.
  bool bump = false;
  Vec3 bump_at_D = Vec3::Zero();
  int bump_point = -1;
  double bump_height_m = 0.0;
  double bump_radius_m = 0.01;
  // The robot in the simulated world when it is not the one planned with (physics.robot_urdf):
  // the real cell's robot, as `props calibrate simulate` makes one. Empty: the planned robot.
  std::string robot_urdf;
};

// A calibration the run uses (calibration: {robot: FILE, die: FILE}): `props calibrate robot`'s
// report.json, whose calibrated URDF replaces robot.urdf, and the JSON `props calibrate die`
// writes, whose pose (in the robot's base frame) replaces die.pose. Empty: none.
struct CalibrationFiles {
  std::string robot_report;
  std::string die_report;
  bool any() const { return !robot_report.empty() || !die_report.empty(); }
};

// A camera of the scenario's own, by name: `props render --views NAME` and the run's images.
struct CameraEntry {
  std::string name;
  Vec3 eye_W = Vec3(3, -3, 3);
  Vec3 target_W = Vec3::Zero();
  Vec3 up_W = Vec3::UnitZ();
  double fov_y_rad = 0.7;
};

struct OutputOptions {
  std::string dir;     // empty: results/runs/<scenario>-<UTC time>/
  bool images = true;  // the preset views and the cameras, at home and at moments of the run
  bool video = false;
  std::vector<CameraEntry> cameras;  // besides the presets iso, top, front, side and grid
  // The controller languages `props run` exports the program in when the run validates (the
  // names of twin/export's table of languages); empty: none.
  std::vector<std::string> export_languages;
};

struct Scenario {
  std::string name;
  std::string file;  // where it was read from
  Workcell cell;
  ProcessParams process;
  PlanningParams planning;
  PhysicsFaults physics;
  CalibrationFiles calibration;
  OutputOptions outputs;
};

}  // namespace props
