#include "twin/calibration/robot_calibration.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>

#include "twin/collision/cell_collision.h"
#include "twin/core/error.h"
#include "twin/files/atomic_file.h"
#include "twin/files/csv.h"

namespace props {
namespace {

std::vector<std::string> measurementHeader(int dof) {
  std::vector<std::string> h = jointHeader(dof);
  h.insert(h.end(), {"x", "y", "z"});
  return h;
}

std::string measurementCsv(int dof, const std::vector<PositionMeasurement>& m) {
  std::string text;
  const auto header = measurementHeader(dof);
  for (size_t i = 0; i < header.size(); ++i) text += (i ? "," : "") + header[i];
  text += "\n";
  for (const PositionMeasurement& r : m) {
    text += csvRow(r.q.data(), dof) + "," + csvRow(r.p_M.data(), 3) + "\n";
  }
  return text;
}

ErrorStats errorsOf(const Eigen::Matrix3Xd& predicted, const std::vector<PositionMeasurement>& m) {
  ErrorStats s;
  s.poses = static_cast<int>(m.size());
  double sum = 0.0, sq = 0.0;
  for (int i = 0; i < s.poses; ++i) {
    const double e = (predicted.col(i) - m[i].p_M).norm();
    sum += e;
    sq += e * e;
    s.max_m = std::max(s.max_m, e);
  }
  if (s.poses > 0) {
    s.mean_m = sum / s.poses;
    s.rms_m = std::sqrt(sq / s.poses);
  }
  return s;
}

std::vector<Eigen::VectorXd> jointsOf(const std::vector<PositionMeasurement>& m) {
  std::vector<Eigen::VectorXd> q;
  for (const auto& r : m) q.push_back(r.q);
  return q;
}

std::map<std::string, Iso3> namedOrigins(const RobotModel& robot, const std::vector<Iso3>& o) {
  std::map<std::string, Iso3> out;
  for (int k = 0; k < robot.chain.dof(); ++k) out[robot.chain.joints[k].name] = o[k];
  return out;
}

}  // namespace

std::vector<PositionMeasurement> readMeasurements(const std::string& path, int dof) {
  std::vector<PositionMeasurement> out;
  const std::vector<Eigen::VectorXd> rows = readNumericCsv(path, measurementHeader(dof));
  // The identification Jacobian is 3 rows a measurement by ~40 columns, held whole.
  if (rows.size() > kMaxMeasurements) {
    throw InputError(path + ": " + std::to_string(rows.size()) + " measurements; at most " +
                     std::to_string(kMaxMeasurements) + " are taken");
  }
  for (const Eigen::VectorXd& row : rows) out.push_back({row.head(dof), row.tail<3>()});
  return out;
}

CalibrationSimulationReport simulateCalibration(const CalibrationSimulation& sim,
                                                const std::string& out_dir) {
  const RobotModel robot = loadUrdfRobot(sim.urdf, sim.urdf_options);
  CalibrationSimulationReport out;
  std::mt19937_64 rng(sim.seed);

  // Candidates within the limits and collision-free (in the cell, or the robot alone).
  const Workcell alone;
  const TriangleMesh no_die;
  Workcell cell = sim.cell ? *sim.cell : alone;
  if (!sim.cell) cell.tool.body_T = {};
  const CellCollision collision(robot, cell, sim.die_W ? *sim.die_W : no_die);
  auto data = collision.makeData();
  const auto free = [&](const Eigen::VectorXd& q) { return !collision.inCollision(q, *data); };
  const std::vector<Eigen::VectorXd> candidates =
      candidatePoses(robot.chain, sim.candidates, sim.margin_rad, free, rng, &out.draws);
  out.candidates = static_cast<int>(candidates.size());
  out.in_cell = sim.cell != nullptr;
  if (out.candidates < sim.poses) {
    throw InputError(sim.urdf + ": only " + std::to_string(out.candidates) +
                     " collision-free poses found within the joint limits, " +
                     std::to_string(sim.poses) + " wanted");
  }
  const CalibrationModel nominal(robot.chain, sim.target_T, Iso3::Identity());
  PoseSelectionOptions select;
  select.criterion = sim.select;
  out.selection = selectPoses(nominal, candidates, sim.poses, select, rng);

  // The true robot, written and read back: its file is what the measurements come from.
  std::filesystem::create_directories(out_dir);
  out.truth = perturbedRobot(robot, sim.target_T, sim.errors, rng);
  const std::string true_urdf = (std::filesystem::path(out_dir) / "true.urdf").string();
  out.rewrite = writeUrdfWithOrigins(sim.urdf, true_urdf, namedOrigins(robot, out.truth.origins),
                                     sim.urdf_options);
  const RobotModel truth = loadUrdfRobot(true_urdf, sim.urdf_options);
  out.files.push_back(true_urdf);

  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<PositionMeasurement> measured;
  double sq = 0.0;
  for (int i : out.selection.chosen) {
    const Vec3 p = forwardKinematics(truth.chain, candidates[i]) * out.truth.target_T;
    // The nominal robot standing where the true base stands in the measuring frame.
    const double e =
        (sim.errors.X_MB * nominal.position(Eigen::VectorXd::Zero(nominal.size()), candidates[i]) -
         p)
            .norm();
    sq += e * e;
    out.nominal_max_m = std::max(out.nominal_max_m, e);
    Vec3 n;
    for (int c = 0; c < 3; ++c) n[c] = sim.noise_sigma_m * noise(rng);
    measured.push_back({candidates[i], p + n});
  }
  out.nominal_rms_m = std::sqrt(sq / static_cast<double>(std::max<size_t>(measured.size(), 1)));
  const std::string csv = (std::filesystem::path(out_dir) / "measurements.csv").string();
  writeFileAtomically(csv, measurementCsv(robot.chain.dof(), measured));
  out.files.push_back(csv);

  if (sim.validation_poses > 0) {
    // Other poses, drawn apart from the candidates, measured without noise: the truth.
    std::mt19937_64 other(sim.seed ^ 0x9e3779b97f4a7c15ULL);
    std::vector<PositionMeasurement> held_out;
    for (const Eigen::VectorXd& q :
         candidatePoses(robot.chain, sim.validation_poses, sim.margin_rad, free, other)) {
      held_out.push_back({q, forwardKinematics(truth.chain, q) * out.truth.target_T});
    }
    const std::string v = (std::filesystem::path(out_dir) / "validation.csv").string();
    writeFileAtomically(v, measurementCsv(robot.chain.dof(), held_out));
    out.files.push_back(v);
  }
  return out;
}

RobotCalibrationReport calibrateRobotFromFiles(const RobotCalibrationJob& job,
                                               const std::string& out_dir) {
  const RobotModel robot = loadUrdfRobot(job.urdf, job.urdf_options);
  const int dof = robot.chain.dof();
  const std::vector<PositionMeasurement> measured = readMeasurements(job.measurements, dof);
  std::vector<PositionMeasurement> held_out;
  if (!job.validation.empty()) held_out = readMeasurements(job.validation, dof);
  const int needed = 3;
  if (static_cast<int>(measured.size()) < needed) {
    throw InputError(job.measurements + ": " + std::to_string(measured.size()) +
                     " measurements; calibration needs at least " + std::to_string(needed) +
                     " (and about 4 per joint to identify every parameter)");
  }

  RobotCalibrationReport out;
  const CalibrationModel model(robot.chain, job.target_T, Iso3::Identity());
  out.parameters = model.parameters();
  out.measurements = static_cast<int>(measured.size());
  out.result = calibrate(model, measured, job.options);
  const Eigen::VectorXd& x = out.result.x;
  out.X_MB = model.base(x);
  out.target_T = model.target(x);
  for (int k = 0; k < dof; ++k) out.zero_offsets.push_back(model.zeroOffset(x, k));

  // The calibrated URDF, read back: its kinematics must be the model's.
  std::filesystem::create_directories(out_dir);
  const std::string path = (std::filesystem::path(out_dir) / "calibrated.urdf").string();
  out.rewrite = writeUrdfWithOrigins(job.urdf, path,
                                     namedOrigins(robot, calibratedJointOrigins(robot, model, x)),
                                     job.urdf_options);
  const RobotModel back = loadUrdfRobot(path, job.urdf_options);
  for (const PositionMeasurement& m : measured) {
    const Vec3 p = forwardKinematics(back.chain, m.q) * out.target_T;
    out.readback_max_m = std::max(out.readback_max_m, (p - model.position(x, m.q)).norm());
  }
  PROPS_DEMAND(out.readback_max_m < 1e-6);

  if (!held_out.empty()) {
    // Before: the nominal kinematics with the base fitted on the measurements.
    const CalibrationResult base_only = [&] {
      CalibrationOptions o = job.options;
      o.max_iterations = 0;
      return calibrate(model, measured, o);
    }();
    out.validation_before = errorsOf(model.positions(base_only.x, jointsOf(held_out)), held_out);
    out.validation_after = errorsOf(model.positions(x, jointsOf(held_out)), held_out);
  }
  return out;
}

}  // namespace props
