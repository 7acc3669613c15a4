// props calibrate simulate|robot|die: kinematic calibration of the robot from measured target
// positions (a laser tracker), a measurement simulator for users without one, and the die's
// registration from probed points (twin/calibration, twin/core/calibration.h).
//
//   props calibrate simulate --urdf U --errors-mm 1 --errors-deg 0.1 --zero-offsets-deg 0.1
//       --noise-mm 0.02 --poses N [--select o1|o4|random] [--seed S] --out DIR
//   props calibrate robot --urdf U --measurements M.csv [--target-xyz-mm x,y,z] [--target-fixed]
//       [--validate V.csv] --out DIR [--json]
//   props calibrate die --die FILE [--unit mm] --points P.csv [--guess-xyz-m x,y,z
//       --guess-rpy-deg r,p,y] [--probe-radius-mm R] --out pose.yaml [--json]
// The die's registration writes the pose block and, beside it (.json), the whole result, which a
// scenario's calibration.die names; it exits 3 (and writes neither) when the points leave a
// direction free or the fit does not converge.

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "twin/app/commands.h"
#include "twin/app/robot_options.h"
#include "twin/cad/die_model.h"
#include "twin/calibration/die_registration.h"
#include "twin/calibration/robot_calibration.h"
#include "twin/core/error.h"
#include "twin/core/mesh.h"
#include "twin/files/atomic_file.h"
#include "twin/pipeline/calibration_reports.h"
#include "twin/pipeline/report.h"
#include "twin/scenario/scenario_loader.h"

namespace props {
namespace {

namespace fs = std::filesystem;
constexpr double kMm = 1e-3;

// "x,y,z": three finite numbers.
Vec3 parseTriple(const std::string& text, const char* flag) {
  Vec3 v;
  std::stringstream in(text);
  std::string cell;
  int n = 0;
  while (std::getline(in, cell, ',')) {
    char* end = nullptr;
    const double d = std::strtod(cell.c_str(), &end);
    if (n >= 3 || end == cell.c_str() || *end != '\0' || !std::isfinite(d)) n = 4;
    if (n < 3) v[n] = d;
    ++n;
  }
  if (n != 3) {
    throw InputError(std::string(flag) + ": expected three numbers x,y,z, got '" + text + "'");
  }
  return v;
}

PoseCriterion parseCriterion(const std::string& s) {
  if (s == "o1") return PoseCriterion::kO1;
  if (s == "o4") return PoseCriterion::kO4;
  if (s == "random") return PoseCriterion::kRandom;
  throw InputError("--select: expected o1, o4 or random, got '" + s + "'");
}

nlohmann::json observabilityJson(const Observability& o) {
  return {{"cond", o.cond}, {"o1", o.o1}, {"o2", o.o2}, {"o3", o.o3}, {"o4", o.o4}};
}

struct SimulateArgs {
  std::string urdf, scenario, out, select = "o4", target = "0,0,0", base_xyz = "0,0,0",
                                   base_rpy = "0,0,0";
  RobotFlags robot;
  double errors_mm = 1.0, errors_deg = 0.1, zero_offsets_deg = 0.1, noise_mm = 0.02;
  double target_errors_mm = -1.0;  // negative: errors_mm
  int poses = 50, candidates = 1000, validation_poses = 500;
  std::uint64_t seed = 1;
};

void runSimulate(const SimulateArgs& a) {
  CalibrationSimulation sim;
  sim.urdf = a.urdf;
  sim.urdf_options = a.robot.options();
  // With a scenario, the poses are collision-free in its cell (its parts, its die, the tool on
  // the flange) and the robot is the scenario's unless --urdf names another.
  Scenario scenario;
  TriangleMesh die_W;
  if (!a.scenario.empty()) {
    scenario = loadScenario(a.scenario);
    if (sim.urdf.empty()) sim.urdf = scenario.cell.robot.urdf_file;
    sim.urdf_options = scenarioRobotOptions(scenario, a.robot);
    if (!scenario.cell.die.cad_file.empty()) {
      die_W = transformedMesh(importScenarioDie(scenario).mesh, scenario.cell.die.X_WD);
    }
    sim.cell = &scenario.cell;
    sim.die_W = &die_W;
  }
  if (sim.urdf.empty()) throw InputError("calibrate simulate: expected --urdf or --scenario");
  sim.errors.origin_sigma_m = a.errors_mm * kMm;
  sim.errors.target_sigma_m = (a.target_errors_mm >= 0.0 ? a.target_errors_mm : a.errors_mm) * kMm;
  sim.errors.origin_sigma_rad = a.errors_deg * kDegree;
  sim.errors.zero_offset_sigma_rad = a.zero_offsets_deg * kDegree;
  sim.noise_sigma_m = a.noise_mm * kMm;
  sim.poses = a.poses;
  sim.select = parseCriterion(a.select);
  sim.seed = a.seed;
  sim.target_T = parseTriple(a.target, "--target-xyz-mm") * kMm;
  sim.errors.X_MB = poseFromXyzRpy(parseTriple(a.base_xyz, "--base-xyz-m"),
                                   parseTriple(a.base_rpy, "--base-rpy-deg") * kDegree);
  sim.candidates = a.candidates;
  sim.validation_poses = a.validation_poses;
  if (sim.candidates < sim.poses) {
    throw InputError("--candidates: " + std::to_string(sim.candidates) + " is fewer than --poses " +
                     std::to_string(sim.poses));
  }
  const CalibrationSimulationReport r = simulateCalibration(sim, a.out);
  nlohmann::json j = {
      {"urdf", sim.urdf},
      {"scenario", a.scenario},
      {"poses", a.poses},
      {"select", a.select},
      {"seed", a.seed},
      {"candidates", r.candidates},
      {"draws", r.draws},
      {"in_cell", r.in_cell},
      {"identifiable", r.selection.identifiable},
      {"observability", observabilityJson(r.selection.observability)},
      {"nominal_rms_mm", r.nominal_rms_m / kMm},
      {"nominal_max_mm", r.nominal_max_m / kMm},
      {"true_target_xyz_mm",
       {r.truth.target_T.x() / kMm, r.truth.target_T.y() / kMm, r.truth.target_T.z() / kMm}},
      {"meshes_rewritten", r.rewrite.meshes_rewritten},
      {"files", r.files}};
  writeFileAtomically((fs::path(a.out) / "simulation.json").string(), j.dump(2) + "\n");
  std::cout << "props calibrate simulate: " << a.poses << " poses chosen by " << a.select
            << " from " << r.candidates << " candidates (of " << r.draws << " drawn) "
            << (r.in_cell ? "collision-free in the cell" : "free of self-collision")
            << "; the nominal robot is " << r.nominal_rms_m / kMm << " mm rms ("
            << r.nominal_max_m / kMm << " mm max) from the true one there; cond "
            << r.selection.observability.cond << "\n";
  for (const std::string& f : r.files) std::cout << "wrote " << f << "\n";
}

struct RobotArgs {
  std::string urdf, measurements, validate, out, target = "0,0,0";
  RobotFlags robot;
  bool json = false;
  bool target_fixed = false;
};

// report.json: the fit, the parameters identified and fixed, the base, the target and the
// zero offsets, and the held-out check when there is one.
nlohmann::json robotReportJson(const RobotArgs& a, const RobotCalibrationReport& r) {
  const CalibrationResult& c = r.result;
  nlohmann::json identified = nlohmann::json::array(), fixed = nlohmann::json::array(),
                 parameters = nlohmann::json::array();
  for (int i : c.identified) identified.push_back(r.parameters[i].name);
  for (size_t i = 0; i < c.fixed.size(); ++i) {
    fixed.push_back({{"name", r.parameters[c.fixed[i]].name}, {"why", c.why_fixed[i]}});
  }
  for (int i : c.identified) {
    const CalibrationParameter& p = r.parameters[i];
    const double unit = p.length() ? kMm : kDegree;
    parameters.push_back({{"name", p.name},
                          {"unit", p.length() ? "mm" : "deg"},
                          {"value", c.x[i] / unit},
                          {"std", c.std_dev[i] / unit}});
  }
  nlohmann::json zero = nlohmann::json::array();
  for (double z : r.zero_offsets) zero.push_back(z / kDegree);
  const Vec3 rpy = rpyFromRotation(r.X_MB.linear()) / kDegree;
  nlohmann::json j = {
      {"urdf", a.urdf},
      {"measurements", r.measurements},
      {"rms_before_mm", c.rms_before_m / kMm},
      {"max_before_mm", c.max_before_m / kMm},
      {"rms_after_mm", c.rms_after_m / kMm},
      {"max_after_mm", c.max_after_m / kMm},
      {"identified", identified},
      {"fixed", fixed},
      {"cond", c.observability.cond},
      {"o1", c.observability.o1},
      {"o4", c.observability.o4},
      {"observability", observabilityJson(c.observability)},
      {"sigma_mm", c.sigma_m / kMm},
      {"predicted_rms_mm", c.predicted_rms_m / kMm},
      {"predicted_max_mm", c.predicted_max_m / kMm},
      {"iterations", c.iterations},
      {"converged", c.converged},
      {"parameters", parameters},
      {"base",
       {{"xyz_m", {r.X_MB.translation().x(), r.X_MB.translation().y(), r.X_MB.translation().z()}},
        {"rpy_deg", {rpy.x(), rpy.y(), rpy.z()}}}},
      {"target_xyz_mm", {r.target_T.x() / kMm, r.target_T.y() / kMm, r.target_T.z() / kMm}},
      {"zero_offsets_deg", zero},
      {"readback_max_m", r.readback_max_m},
      {"meshes_rewritten", r.rewrite.meshes_rewritten},
      // Relative to this report's folder: the scenario's calibration.robot reads it from there.
      {"calibrated_urdf", "calibrated.urdf"},
      {"calibrated_urdf_sha256",
       fileSha256((fs::path(a.out) / "calibrated.urdf").string(), "calibrated URDF")}};
  if (r.validation_after.poses > 0) {
    j["validation"] = {{"poses", r.validation_after.poses},
                       {"mean_before_mm", r.validation_before.mean_m / kMm},
                       {"max_before_mm", r.validation_before.max_m / kMm},
                       {"mean_after_mm", r.validation_after.mean_m / kMm},
                       {"rms_after_mm", r.validation_after.rms_m / kMm},
                       {"max_after_mm", r.validation_after.max_m / kMm}};
  }
  return j;
}

// The fit in a line, the held-out check, and the files written.
void printRobotReport(const RobotArgs& a, const RobotCalibrationReport& r) {
  const CalibrationResult& c = r.result;
  std::cout << "props calibrate robot: " << r.measurements << " measurements, "
            << c.identified.size() << " parameters identified, " << c.fixed.size() << " fixed; rms "
            << c.rms_before_m / kMm << " mm before, " << c.rms_after_m / kMm << " mm after (max "
            << c.max_after_m / kMm << " mm); cond " << c.observability.cond
            << "; predicted accuracy " << c.predicted_rms_m / kMm << " mm rms\n";
  if (r.validation_after.poses > 0) {
    std::cout << "held out, " << r.validation_after.poses << " poses: mean "
              << r.validation_before.mean_m / kMm << " mm before, "
              << r.validation_after.mean_m / kMm << " mm after (max "
              << r.validation_after.max_m / kMm << " mm)\n";
  }
  std::cout << "wrote " << (fs::path(a.out) / "calibrated.urdf").string() << "\nwrote "
            << (fs::path(a.out) / "report.json").string() << "\n";
}

void runRobot(const RobotArgs& a) {
  RobotCalibrationJob job;
  job.urdf = a.urdf;
  job.urdf_options = a.robot.options();
  job.measurements = a.measurements;
  job.validation = a.validate;
  job.target_T = parseTriple(a.target, "--target-xyz-mm") * kMm;
  job.options.fix_target = a.target_fixed;
  const RobotCalibrationReport r = calibrateRobotFromFiles(job, a.out);
  const nlohmann::json j = robotReportJson(a, r);
  writeFileAtomically((fs::path(a.out) / "report.json").string(), j.dump(2) + "\n");
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  printRobotReport(a, r);
}

struct DieArgs {
  std::string die, unit, points, out, guess_xyz = "0,0,0", guess_rpy = "0,0,0";
  double probe_radius_mm = 0.0;
  bool json = false;
};

void runDie(const DieArgs& a) {
  DieRegistrationJob job;
  job.die = a.die;
  if (!a.unit.empty()) {
    LengthUnit unit;
    if (!lengthUnitFrom(a.unit, unit)) {
      throw InputError("--unit: expected m, mm or in, got '" + a.unit + "'");
    }
    job.unit = unit;
  }
  job.points = a.points;
  job.guess_X_BD = poseFromXyzRpy(parseTriple(a.guess_xyz, "--guess-xyz-m"),
                                  parseTriple(a.guess_rpy, "--guess-rpy-deg") * kDegree);
  job.options.probe_radius_m = a.probe_radius_mm * kMm;
  job.options.reach_m = 0.02 + job.options.probe_radius_m;
  const fs::path out(a.out);
  if (out.has_parent_path() && !fs::is_directory(out.parent_path())) {
    throw InputError("--out: " + a.out + ": its folder does not exist");
  }
  const DieRegistrationReport r = registerDieFromFiles(job);
  const RegistrationResult& g = r.result;
  const Vec3 t = g.X_BD.translation();
  const Vec3 rpy = rpyFromRotation(g.X_BD.linear()) / kDegree;
  nlohmann::json residuals = nlohmann::json::array();
  for (double e : g.residuals_m) {
    residuals.push_back(std::isfinite(e) ? nlohmann::json(e / kMm) : nlohmann::json(nullptr));
  }
  const bool fixed = g.degenerate.empty() && g.converged;
  nlohmann::json j = {{"xyz_m", {t.x(), t.y(), t.z()}},
                      {"rpy_deg", {rpy.x(), rpy.y(), rpy.z()}},
                      {"rms_mm", g.rms_m / kMm},
                      {"max_mm", g.max_m / kMm},
                      {"iterations", g.iterations},
                      {"ms", r.ms},
                      {"degenerate", g.degenerate},
                      {"converged", g.converged},
                      {"points", r.points},
                      {"outliers", g.outliers},
                      {"residuals_mm", residuals},
                      {"min_information_ratio", g.min_information_ratio},
                      {"std_translation_mm", g.std_translation_m / kMm},
                      {"std_rotation_deg", g.std_rotation_rad / kDegree},
                      {"restarts_iterations", g.restarts_iterations},
                      {"die", fs::absolute(a.die).lexically_normal().string()},
                      {"die_sha256", fileSha256(a.die, "die file")},
                      {"probe_radius_mm", a.probe_radius_mm},
                      {"written", fixed ? a.out : ""}};
  // Beside the pose block, the whole result: what a scenario's calibration.die reads.
  fs::path json_file = out;
  json_file.replace_extension(".json");
  if (json_file == out) json_file += ".json";
  if (fixed) {
    writeFileAtomically(json_file.string(), j.dump(2) + "\n");
    writeFileAtomically(a.out, "# props calibrate die " + a.die + " --points " + a.points +
                                   ": the die in the robot's base frame (the world's where the "
                                   "robot stands at the origin)\n" +
                                   scenarioPoseBlock(g.X_BD) + "\n");
  }
  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "props calibrate die: " << r.points << " points on " << r.faces << " faces, "
              << g.iterations << " iterations, " << r.ms << " ms; rms " << g.rms_m / kMm
              << " mm, max " << g.max_m / kMm << " mm, " << g.outliers.size() << " outliers\n"
              << scenarioPoseBlock(g.X_BD) << "\n";
    if (fixed) std::cout << "wrote " << a.out << "\nwrote " << json_file.string() << "\n";
  }
  if (!g.converged) {
    std::cerr << "props calibrate die: the fit did not converge in " << g.iterations
              << " iterations; no pose written\n";
    throw ExitStatus{3};
  }
  if (!g.degenerate.empty()) {
    std::cerr << "props calibrate die: the points cannot fix the pose; free:";
    for (const std::string& d : g.degenerate) std::cerr << " " << d << ";";
    std::cerr << " probe faces that face other ways. No pose written\n";
    throw ExitStatus{3};
  }
}

// calibrate simulate: a true robot made and measured, for users without a laser tracker.
void addCalibrateSimulate(CLI::App* cmd) {
  auto s = std::make_shared<SimulateArgs>();
  CLI::App* sim = cmd->add_subcommand(
      "simulate", "Make a true robot with random errors and measure it at chosen poses");
  sim->add_option("--urdf", s->urdf, "The nominal robot (default: the scenario's)");
  sim->add_option("--scenario", s->scenario,
                  "A cell the poses must be collision-free in (its robot unless --urdf)");
  s->robot.addTo(*sim);
  sim->add_option("--errors-mm", s->errors_mm, "Joint origin errors, mm (sigma per component)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  sim->add_option("--errors-deg", s->errors_deg, "Joint origin angle errors, degrees (sigma)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  sim->add_option("--zero-offsets-deg", s->zero_offsets_deg, "Joint zero offsets, degrees (sigma)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  sim->add_option("--target-errors-mm", s->target_errors_mm,
                  "The target's place errors, mm (sigma per axis; default --errors-mm)")
      ->check(CLI::Range(0.0, 100.0));
  sim->add_option("--noise-mm", s->noise_mm, "Measurement noise, mm (sigma per coordinate)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  sim->add_option("--poses", s->poses, "Measurement poses")
      ->capture_default_str()
      ->check(CLI::Range(3, 100000));
  sim->add_option("--select", s->select, "How the poses are chosen: o1, o4 or random")
      ->capture_default_str();
  sim->add_option("--seed", s->seed, "Random seed")->capture_default_str();
  sim->add_option("--target-xyz-mm", s->target, "The target on the tip link, mm (x,y,z)")
      ->capture_default_str();
  sim->add_option("--base-xyz-m", s->base_xyz,
                  "The robot base's place in the measuring (tracker) frame, m (x,y,z)")
      ->capture_default_str();
  sim->add_option("--base-rpy-deg", s->base_rpy,
                  "The robot base's roll, pitch, yaw in the measuring frame, degrees")
      ->capture_default_str();
  sim->add_option("--candidates", s->candidates, "Random candidate poses to choose from")
      ->capture_default_str()
      ->check(CLI::Range(3, 20000));  // each holds an information matrix while choosing
  sim->add_option("--validation-poses", s->validation_poses,
                  "Other poses measured without noise into validation.csv (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  sim->add_option("--out", s->out, "Folder for true.urdf, measurements.csv, validation.csv")
      ->required();
  sim->callback([s] { runSimulate(*s); });
}

// calibrate robot: the kinematics identified from measured target positions.
void addCalibrateRobot(CLI::App* cmd) {
  auto r = std::make_shared<RobotArgs>();
  CLI::App* rob = cmd->add_subcommand(
      "robot", "Identify the robot's kinematics from measured target positions");
  rob->add_option("--urdf", r->urdf, "The nominal robot")->required();
  r->robot.addTo(*rob);
  rob->add_option("--measurements", r->measurements,
                  "CSV q1,...,qN,x,y,z (radians; the target in metres, measuring frame)")
      ->required();
  rob->add_option("--target-xyz-mm", r->target, "The target's nominal place on the tip link, mm")
      ->capture_default_str();
  rob->add_option("--validate", r->validate, "Held-out measurements (same CSV) to check against");
  rob->add_flag("--target-fixed", r->target_fixed,
                "The target's place (--target-xyz-mm) is known: hold it, and identify the tip's "
                "place along the last axis instead");
  rob->add_option("--out", r->out, "Folder for calibrated.urdf and report.json")->required();
  rob->add_flag("--json", r->json, "Print the report as JSON");
  rob->callback([r] { runRobot(*r); });
}

// calibrate die: the die's registration from points probed on its faces.
void addCalibrateDie(CLI::App* cmd) {
  auto d = std::make_shared<DieArgs>();
  CLI::App* die = cmd->add_subcommand(
      "die", "The die's pose in the robot's base frame from points probed on its faces");
  die->add_option("--die", d->die, "The die's CAD file (IGES or STEP)")->required();
  die->add_option("--unit", d->unit, "The file's unit over the one it states (m, mm or in)");
  die->add_option("--points", d->points, "CSV x,y,z: probed points, metres, base frame")
      ->required();
  die->add_option("--guess-xyz-m", d->guess_xyz, "The die's modelled position, m (x,y,z)")
      ->capture_default_str();
  die->add_option("--guess-rpy-deg", d->guess_rpy,
                  "The die's modelled roll, pitch, yaw (fixed axes), degrees")
      ->capture_default_str();
  die->add_option("--probe-radius-mm", d->probe_radius_mm,
                  "A touch probe's ball radius: its centre was recorded")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  die->add_option("--out", d->out, "The pose block to write (YAML)")->required();
  die->add_flag("--json", d->json, "Print the result as JSON");
  die->callback([d] { runDie(*d); });
}

}  // namespace

void addCalibrateCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Calibrate the robot's kinematics from measurements, or register the die");
  cmd->require_subcommand(1);
  addCalibrateSimulate(cmd);
  addCalibrateRobot(cmd);
  addCalibrateDie(cmd);
}

}  // namespace props
