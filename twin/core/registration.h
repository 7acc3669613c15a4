#pragma once
// The die's pose from points probed on it (a touch probe or a distance sensor on the tool): the
// points, in the robot's base frame, fitted to the die's exact faces by Gauss-Newton on their
// point-to-surface distances (iteratively reweighted, Tukey's biweight, so that a bad probe does
// not pull the pose), from a starting pose within a few millimetres and degrees.

#include <string>
#include <vector>

#include "twin/core/contact_surface.h"
#include "twin/core/geometry.h"
#include "twin/core/surface_patch.h"

namespace props {

struct RegistrationOptions {
  int max_iterations = 50;
  double probe_radius_m = 0.0;  // a touch probe's ball: its centre is this far outside the face
  // How far from the faces (as posed by the guess) a point is looked for: at least the guess's
  // error plus the probe radius.
  double reach_m = 0.02;
  // A direction whose information is below this share of the largest (rotations scaled by the
  // points' spread) is free: the points cannot fix it.
  double degenerate_ratio = 1e-6;
  double noise_floor_m = 5e-6;  // the robust scale's lower bound (probes are rarely better)
  // A fit whose rms residual is above this is suspect (points matched to the wrong faces): it
  // is tried from other starts, and reported if none does better.
  double suspect_rms_m = 1e-4;
};

struct RegistrationResult {
  Iso3 X_BD = Iso3::Identity();     // the die (its file's frame, metres) in the base frame
  std::vector<double> residuals_m;  // signed, per point (NaN: no face within reach)
  std::vector<int> outliers;        // points given (almost) no weight at the end
  double rms_m = 0.0, max_m = 0.0;  // over the points that are not outliers
  int iterations = 0;               // of the fit kept
  int restarts_iterations = 0;      // of the other starts tried (see registerPoints)
  bool converged = false;
  // The estimate's own accuracy, from its covariance: the position's and the angle's standard
  // deviations (root of the trace of each block).
  double std_translation_m = 0.0, std_rotation_rad = 0.0;
  // The directions the points leave free, in words ("translation along (0, 0, 1)", "rotation
  // about (0, 0, 1) through (0.1, 0, 0.05) m"), base frame; empty when all six are fixed.
  std::vector<std::string> degenerate;
  double min_information_ratio = 0.0;  // smallest / largest eigenvalue of the scaled information
};

// Fits the points p_B to the surface. A fit left with outliers or an rms above suspect_rms_m is
// tried again from twelve starts about the guess (5 degrees, 5 mm), keeping the one of lowest
// robust cost. `surface` is the die's in its own frame (X_WD = identity);
// `faces[f]` the same faces, for their oriented normals (the outward side where a probe radius
// is compensated). Throws std::invalid_argument for fewer than 3 points.
RegistrationResult registerPoints(ContactSurface& surface,
                                  const std::vector<const SurfacePatch*>& faces,
                                  const std::vector<Vec3>& p_B, const Iso3& guess_X_BD,
                                  const RegistrationOptions& options = {});

// n of the candidate surface points (die frame, with outward normals) that together fix the
// pose best: greedily the point that most raises the smallest eigenvalue of the scaled
// information (where to probe). Indices into the candidates.
std::vector<int> chooseProbePoints(const std::vector<Vec3>& p_D, const std::vector<Vec3>& n_D,
                                   int n);

}  // namespace props
