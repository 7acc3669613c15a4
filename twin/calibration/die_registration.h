#pragma once
// The die's registration as files: its CAD file (exact faces through the CAD adapter) and a CSV
// of points probed on it in the robot's base frame, in; its pose in that frame, out.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "twin/core/die.h"
#include "twin/core/registration.h"
#include "twin/core/scenario.h"

namespace props {

struct DieRegistrationJob {
  std::string die;                     // IGES or STEP (exact faces)
  std::optional<LengthUnit> unit;      // over the file's own (a warning names both)
  std::string points;                  // CSV x,y,z, metres, base frame
  Iso3 guess_X_BD = Iso3::Identity();  // the die's pose as the cell model has it
  RegistrationOptions options;
};

struct DieRegistrationReport {
  RegistrationResult result;
  int points = 0;
  int faces = 0;
  double ms = 0.0;  // the fit alone (the import is not counted)
  std::vector<std::string> import_warnings;
};

// Throws InputError for a die without exact faces (STL), bad files or fewer than 3 points.
DieRegistrationReport registerDieFromFiles(const DieRegistrationJob& job);

// The fit on a die already imported (tests and the closed loop).
RegistrationResult registerDie(const DieModel& die, const std::vector<Vec3>& p_B,
                               const Iso3& guess_X_BD, const RegistrationOptions& options);

// n points to probe, chosen on a grid of the die's faces (about 40 x 40 over its box) at least
// edge_margin_m from their face's boundary, to fix the pose best (chooseProbePoints); die frame,
// with their outward normals.
void probePlan(const DieModel& die, int n, double edge_margin_m, std::vector<Vec3>& p_D,
               std::vector<Vec3>& n_D);

// What a probe would record at the planned points on the die posed at X_BD: the point (or the
// ball's centre, probe_radius_m out along the normal) with Gaussian noise of noise_m per
// coordinate, base frame.
std::vector<Vec3> simulatedProbePoints(const std::vector<Vec3>& p_D, const std::vector<Vec3>& n_D,
                                       const Iso3& X_BD, double probe_radius_m, double noise_m,
                                       std::uint64_t seed);

// "pose: {xyz_m: [x, y, z], rpy_deg: [r, p, y]}", the scenario's form, to the micrometre and
// the microdegree.
std::string scenarioPoseBlock(const Iso3& X);

}  // namespace props
