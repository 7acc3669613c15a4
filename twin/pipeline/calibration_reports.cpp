#include "twin/pipeline/calibration_reports.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "twin/core/error.h"
#include "twin/core/file_name.h"
#include "twin/core/input_file.h"
#include "twin/core/sha256.h"

namespace props {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json parse(const std::string& path, const char* what) {
  const std::string text = readInputFile(path, what);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(path + ": not a " + what + " (not JSON: " + e.what() + ")");
  }
}

const json& field(const json& j, const std::string& path, const char* key, const char* what) {
  if (!j.is_object() || !j.contains(key)) {
    throw InputError(path + ": key '" + key + "' missing: not a " + what);
  }
  return j.at(key);
}

double number(const json& j, const std::string& path, const char* key, const char* what) {
  const json& v = field(j, path, key, what);
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    throw InputError(path + ": key '" + key + "': expected a number");
  }
  return v.get<double>();
}

Vec3 triple(const json& j, const std::string& path, const char* key, const char* what) {
  const json& v = field(j, path, key, what);
  if (!v.is_array() || v.size() != 3) {
    throw InputError(path + ": key '" + key + "': expected three numbers");
  }
  Vec3 out;
  for (int k = 0; k < 3; ++k) {
    if (!v[k].is_number() || !std::isfinite(v[k].get<double>())) {
      throw InputError(path + ": key '" + key + "': expected three numbers");
    }
    out[k] = v[k].get<double>();
  }
  return out;
}

}  // namespace

std::string fileSha256(const std::string& path, const char* what) {
  return sha256Hex(readInputFile(path, what));
}

RobotCalibrationFile readRobotCalibrationFile(const std::string& path) {
  const char* what = "props calibrate robot report";
  const json j = parse(path, what);
  RobotCalibrationFile out;
  out.report = path;
  const json& urdf = field(j, path, "calibrated_urdf", what);
  const json& sha = field(j, path, "calibrated_urdf_sha256", what);
  if (!urdf.is_string() || !sha.is_string()) {
    throw InputError(path + ": keys 'calibrated_urdf', 'calibrated_urdf_sha256': expected text");
  }
  // A file beside the report, as props calibrate robot writes it: a name from a file is no path.
  const std::string name = urdf.get<std::string>();
  if (!isSafeFileName(name)) {
    throw InputError(path + ": key 'calibrated_urdf': " + safeFileNameRule() +
                     " (a file beside the report), got '" + safeFileNameFrom(name) + "'");
  }
  out.urdf = (fs::path(path).parent_path() / name).lexically_normal().string();
  out.urdf_sha256 = sha.get<std::string>();
  const std::string now = fileSha256(out.urdf, "calibrated URDF");
  if (now != out.urdf_sha256) {
    throw InputError(path + ": the calibrated URDF " + out.urdf +
                     " has changed since the calibration (SHA-256 " + now.substr(0, 12) +
                     ", the report's " + out.urdf_sha256.substr(0, 12) + ")");
  }
  out.rms_after_mm = number(j, path, "rms_after_mm", what);
  const json& identified = field(j, path, "identified", what);
  out.identified = identified.is_array() ? static_cast<int>(identified.size()) : 0;
  return out;
}

DieRegistrationFile readDieRegistrationFile(const std::string& path) {
  const char* what = "props calibrate die result";
  const json j = parse(path, what);
  DieRegistrationFile out;
  out.report = path;
  const json& degenerate = field(j, path, "degenerate", what);
  const json& converged = field(j, path, "converged", what);
  if (!degenerate.is_array() || !degenerate.empty() || !converged.is_boolean() ||
      !converged.get<bool>()) {
    throw InputError(path +
                     ": the registration did not fix the die's pose (degenerate or not "
                     "converged): it cannot place the die");
  }
  out.X_BD = poseFromXyzRpy(triple(j, path, "xyz_m", what),
                            triple(j, path, "rpy_deg", what) * (M_PI / 180.0));
  out.rms_mm = number(j, path, "rms_mm", what);
  out.points = static_cast<int>(number(j, path, "points", what));
  const json& sha = field(j, path, "die_sha256", what);
  if (!sha.is_string()) throw InputError(path + ": key 'die_sha256': expected text");
  out.die_sha256 = sha.get<std::string>();
  return out;
}

CalibrationRow calibrationRow(const RobotCalibrationFile* robot, const DieRegistrationFile* die) {
  CalibrationRow r;
  std::string label;
  if (robot) {
    r.robot_report = robot->report;
    r.robot_urdf = robot->urdf;
    r.robot_urdf_sha256 = robot->urdf_sha256;
    r.robot_rms_after_mm = robot->rms_after_mm;
    r.robot_identified = robot->identified;
    label = "robot " + fs::path(robot->urdf).filename().string() + " (sha256 " +
            robot->urdf_sha256.substr(0, 12) + ")";
  }
  if (die) {
    r.die_report = die->report;
    const Vec3 t = die->X_BD.translation();
    const Vec3 a = rpyFromRotation(die->X_BD.linear()) * (180.0 / M_PI);
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "{\"xyz_m\": [%.9f, %.9f, %.9f], \"rpy_deg\": [%.7f, %.7f, %.7f]}", t.x(), t.y(),
                  t.z(), a.x(), a.y(), a.z());
    r.die_pose_json = buf;
    r.die_rms_mm = die->rms_mm;
    r.die_points = die->points;
    label += std::string(label.empty() ? "" : ", ") + "die registered from " +
             std::to_string(die->points) + " points (" + fs::path(die->report).filename().string() +
             ")";
  }
  r.label = label;
  return r;
}

}  // namespace props
