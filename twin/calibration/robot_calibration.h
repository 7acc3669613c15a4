#pragma once
// Kinematic calibration as files: the measurement simulator (a true robot with stated errors,
// the chosen poses measured with noise) and the identification (measurements in, the calibrated
// URDF out, checked by reading it back). The mathematics is the core's (twin/core/calibration.h).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "twin/core/calibration_poses.h"
#include "twin/core/mesh.h"
#include "twin/core/workcell.h"
#include "twin/urdf/urdf_writer.h"

namespace props {

struct CalibrationSimulation {
  std::string urdf;
  UrdfOptions urdf_options;
  // The cell the poses must be collision-free in (null: the robot alone, self-collision only).
  const Workcell* cell = nullptr;
  const TriangleMesh* die_W = nullptr;
  KinematicErrorOptions errors;
  double noise_sigma_m = 2e-5;  // per coordinate of a measurement
  int poses = 50;
  PoseCriterion select = PoseCriterion::kO4;
  std::uint64_t seed = 1;
  Vec3 target_T = Vec3::Zero();  // the target's nominal position on the tip link
  int candidates = 1000;
  double margin_rad = 0.05;    // candidates keep this far inside every joint limit
  int validation_poses = 500;  // other poses measured without noise (0: none)
};

struct CalibrationSimulationReport {
  int candidates = 0;    // collision-free candidates found
  long draws = 0;        // random configurations drawn for them
  bool in_cell = false;  // checked against a cell (else the robot's own links only)
  PoseSelection selection;
  TrueRobot truth;
  UrdfRewrite rewrite;
  std::vector<std::string> files;
  double nominal_rms_m = 0.0, nominal_max_m = 0.0;  // nominal vs true at the chosen poses
};

// Writes out_dir/true.urdf, measurements.csv (q1..qN,x,y,z; radians, metres in M) and, with
// validation_poses, validation.csv. The true robot is read back from true.urdf for the
// measurements. Throws InputError for a bad URDF, too few collision-free candidates or a folder
// that cannot be written.
CalibrationSimulationReport simulateCalibration(const CalibrationSimulation& sim,
                                                const std::string& out_dir);

struct RobotCalibrationJob {
  std::string urdf;
  UrdfOptions urdf_options;
  std::string measurements;  // CSV q1..qN,x,y,z
  std::string validation;    // optional CSV of the same form, held out
  Vec3 target_T = Vec3::Zero();
  CalibrationOptions options;
};

struct ErrorStats {
  int poses = 0;
  double mean_m = 0.0, rms_m = 0.0, max_m = 0.0;
};

struct RobotCalibrationReport {
  std::vector<CalibrationParameter> parameters;
  CalibrationResult result;
  int measurements = 0;
  ErrorStats validation_before, validation_after;  // poses = 0 without validation
  double readback_max_m = 0.0;  // calibrated.urdf's FK against the model at the measured poses
  UrdfRewrite rewrite;
  Iso3 X_MB = Iso3::Identity();
  Vec3 target_T = Vec3::Zero();
  std::vector<double> zero_offsets;  // per joint, radians (metres if prismatic)
};

// Identifies the robot from the measurements and writes out_dir/calibrated.urdf. Throws
// InputError for bad files, naming the file and line.
RobotCalibrationReport calibrateRobotFromFiles(const RobotCalibrationJob& job,
                                               const std::string& out_dir);

constexpr std::size_t kMaxMeasurements = 100000;

// Reads a measurement CSV for a chain of `dof` joints (at most kMaxMeasurements rows, else an
// InputError).
std::vector<PositionMeasurement> readMeasurements(const std::string& path, int dof);

}  // namespace props
