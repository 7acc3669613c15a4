#pragma once
// The cell: the robot's placement, the die, tables and tool stands built from the paper's
// primitives, and the polishing tool with its compliance. Value types with defaults; the
// scenario adapter fills them from a file, and every length is metres, every angle radians.

#include <string>
#include <vector>

#include "twin/core/enum_names.h"
#include "twin/core/polyhedron.h"

namespace props {

// A robot in the cell: where its model comes from and where its base stands.
struct RobotPlacement {
  std::string urdf_file;                   // absolute or relative to the working directory
  std::vector<std::string> package_paths;  // searched for package:// URIs
  std::string base_link;                   // empty: the URDF's root link
  std::string tip_link;                    // empty: tool0, else the single deepest leaf
  Iso3 X_WB = Iso3::Identity();            // robot base in the world (cell) frame
  // The arm's home, where the program starts and ends (robot.home_deg); empty: the middle of
  // each joint's range.
  std::vector<double> home;
  // The controller's export settings (robot.export): INFORM's pulses per degree of each axis
  // (empty: 1000 each, said in the job).
  std::vector<double> inform_pulses_per_deg;
};

enum class LengthUnit { kMetre, kMillimetre, kInch };
template <>
const std::vector<std::pair<LengthUnit, const char*>>& enumNames<LengthUnit>();
const char* toString(LengthUnit unit);
double metresPer(LengthUnit unit);
// The unit toString names ("m", "mm", "in"); false for any other name.
bool lengthUnitFrom(const std::string& name, LengthUnit& unit);

// The die: its CAD file, the unit its coordinates are in, and where it sits. Importing the CAD
// is the CAD adapter's job; the cell keeps the entry.
struct DieEntry {
  std::string name = "die";
  std::string cad_file;
  LengthUnit unit = LengthUnit::kMillimetre;
  Iso3 X_WD = Iso3::Identity();
  bool lenient = false;     // accept a damaged STEP/IGES file, listing what was lost
  bool unit_given = false;  // die.unit written in the scenario: it overrides a file's own unit
  double scale = 1.0;       // die.scale
};

enum class PartKind { kTable, kToolStand, kFixture };
template <>
const std::vector<std::pair<PartKind, const char*>>& enumNames<PartKind>();
const char* toString(PartKind kind);

// A static part of the cell (working table, tool stand, fixture): a union of convex polyhedra.
struct CellPart {
  std::string name;
  PartKind kind = PartKind::kTable;
  Iso3 X_WP = Iso3::Identity();
  ConvexUnion shape_P;  // in the part frame
};

enum class TipShape { kSphere, kDisc };
template <>
const std::vector<std::pair<TipShape, const char*>>& enumNames<TipShape>();
const char* toString(TipShape shape);

// The polishing tool's compliance: a spring-loaded prismatic joint along the approach direction.
struct Compliance {
  Vec3 axis_T = Vec3::UnitZ();  // unit, in the tool frame, pointing from flange to tip
  double stroke_m = 0.01;
  double stiffness_n_per_m = 2000.0;
  double preload_n = 5.0;
  double damping_n_s_per_m = 20.0;
  // The compression that gives `force_n`: (force - preload) / stiffness. Polish points are
  // commanded this far past the surface (TrajectoryOptions::press_depth_m).
  double pressDepthFor(double force_n) const { return (force_n - preload_n) / stiffness_n_per_m; }
};

struct Tool {
  std::string name = "tool";
  Iso3 X_FT = Iso3::Identity();  // tool frame on the robot's flange (tip link)
  Iso3 X_TC = Iso3::Identity();  // tool centre point in the tool frame; its z is the tool axis
  TipShape tip_shape = TipShape::kSphere;
  double tip_radius_m = 0.01;
  Compliance compliance;
  ConvexUnion body_T;  // holder and spindle, in the tool frame

  // The tool centre point on the flange: X_FT X_TC.
  Iso3 X_FC() const { return X_FT * X_TC; }
  // The compliance axis (unit), in the TCP frame C and in the flange frame F.
  Vec3 complianceAxis_C() const {
    return (X_TC.linear().transpose() * compliance.axis_T).normalized();
  }
  Vec3 complianceAxis_F() const { return (X_FT.linear() * compliance.axis_T).normalized(); }
};

struct Workcell {
  RobotPlacement robot;
  DieEntry die;
  std::vector<CellPart> parts;
  Tool tool;
};

}  // namespace props
