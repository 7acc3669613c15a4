#pragma once
// The calibration files a scenario names (calibration: {robot, die}), read for the run: the
// report.json of `props calibrate robot` (its fields calibrated_urdf, a path relative to the
// report's folder, calibrated_urdf_sha256, rms_after_mm, identified) and the JSON `props
// calibrate die` writes beside its pose block (xyz_m, rpy_deg, degenerate, converged, rms_mm,
// points, die_sha256). The app writes them (twin/app/calibrate_command.cpp); these are the
// fields it promises, and the only ones read.

#include <string>

#include "twin/core/geometry.h"
#include "twin/db/database.h"

namespace props {

struct RobotCalibrationFile {
  std::string report;       // the report's path
  std::string urdf;         // the calibrated URDF's path
  std::string urdf_sha256;  // as the report records it, checked against the file
  double rms_after_mm = 0.0;
  int identified = 0;
};

struct DieRegistrationFile {
  std::string report;
  Iso3 X_BD = Iso3::Identity();  // the die in the robot's base frame
  double rms_mm = 0.0;
  int points = 0;
  std::string die_sha256;  // of the CAD file registered
};

// Throw InputError naming the file (and the key) for a file that is not such a report, a
// calibrated URDF changed since (its SHA-256), or a registration that did not fix the pose.
RobotCalibrationFile readRobotCalibrationFile(const std::string& path);
DieRegistrationFile readDieRegistrationFile(const std::string& path);

// The SHA-256 of a file's bytes (an InputError when it cannot be read).
std::string fileSha256(const std::string& path, const char* what);

// The task's calibration row from what the run used, with the label its exports carry.
CalibrationRow calibrationRow(const RobotCalibrationFile* robot, const DieRegistrationFile* die);

}  // namespace props
