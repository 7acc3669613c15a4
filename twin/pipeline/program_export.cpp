#include "twin/pipeline/program_export.h"

#include <fstream>
#include <sstream>

#include "twin/core/error.h"
#include "twin/core/export_gate.h"
#include "twin/core/input_file.h"
#include "twin/core/sha256.h"
#include "twin/files/atomic_file.h"
#include "twin/pipeline/report.h"
#include "twin/pipeline/trajectory_file.h"

namespace props {

namespace fs = std::filesystem;

namespace {

std::string header(std::int64_t task, const std::string& scenario, const std::string& robot,
                   const std::string& sha, const std::string& calibration) {
  return std::string("PROPS twin ") + PROPS_VERSION + ", task " + std::to_string(task) +
         ", scenario " + scenario + ", robot " + robot + "\ntrajectory sha256 " + sha +
         "\ncalibration " + calibration;
}

// The metric's value as the database holds it (JSON text, parsed); null when absent or not JSON.
nlohmann::json metric(const std::vector<std::pair<std::string, std::string>>& metrics,
                      const std::string& name) {
  for (const auto& [n, v] : metrics) {
    if (n == name) return nlohmann::json::parse(v, nullptr, false);
  }
  return nullptr;
}

// What the task's stages stored that the gate decides on: the collision stage's and the physics
// stage's metrics, the physics run's failed segments.
GateEvidence taskEvidence(Database& db, std::int64_t task,
                          const std::vector<std::pair<std::string, std::string>>& metrics) {
  GateEvidence e;
  const nlohmann::json sha = metric(metrics, "trajectory.sha256");
  e.trajectory = sha.is_string() && !sha.get<std::string>().empty();
  const nlohmann::json configurations = metric(metrics, "collision.colliding_configurations");
  const nlohmann::json moves = metric(metrics, "collision.colliding_moves");
  if (configurations.is_number_integer() && moves.is_number_integer()) {
    e.collision = CollisionEvidence{configurations.get<long>(), moves.get<long>()};
  }
  const nlohmann::json validated = metric(metrics, "contact.validated");
  if (validated.is_boolean()) {
    const std::vector<std::string> failed = db.loadFailedSegments(task);
    e.physics = PhysicsEvidence{validated.get<bool>(), failed.size(),
                                failed.empty() ? std::string() : failed.front()};
  }
  return e;
}

}  // namespace

ExportSource exportSourceFromTask(Database& db, std::int64_t task, const fs::path& trajectory_file,
                                  const std::vector<double>& inform_pulses_per_deg) {
  const TaskRow t = db.taskRow(task);  // throws for a task the database lacks
  const std::string where = db.path() + ": task " + std::to_string(task);
  if (t.robot_id == 0 || t.tool_id == 0) {
    throw InputError(where + " has no robot or tool stored (it failed before its devices)");
  }
  ExportSource src;
  src.task = task;
  src.scenario = t.scenario_name;
  src.robot = db.robotName(t.robot_id);
  src.chain = db.loadChain(t.robot_id);
  const Tool tool = db.loadTool(t.tool_id);
  const auto X_WB = db.loadLayoutPose(task, "robot");
  const auto X_WD = db.loadLayoutPose(task, "die");
  if (!X_WB || !X_WD) throw InputError(where + " has no layout of its robot and die");
  if (inform_pulses_per_deg.size() > 0 &&
      inform_pulses_per_deg.size() != static_cast<std::size_t>(src.chain.dof())) {
    throw InputError("--pulses-per-deg: expected " + std::to_string(src.chain.dof()) +
                     " values, got " + std::to_string(inform_pulses_per_deg.size()));
  }
  // Pulses per degree: those given, else the task's (robot.export, as its devices stage stored
  // them).
  src.settings.inform_pulses_per_deg = inform_pulses_per_deg;
  if (src.settings.inform_pulses_per_deg.empty()) {
    src.settings.inform_pulses_per_deg =
        db.loadExportSettings(task).value_or(std::vector<double>{});
  }
  const auto metrics = db.loadMetrics(task);
  // The trajectory: the file the task's stages named.
  std::error_code ec;
  if (!fs::is_regular_file(trajectory_file, ec)) {
    throw InputError(trajectory_file.string() + ": no such file (" + where +
                     "'s trajectory; its run folder is " +
                     (t.run_dir.empty() ? std::string("not recorded") : t.run_dir) + ")");
  }
  const std::string text = readInputFile(trajectory_file.string(), "trajectory file");
  src.trajectory_sha256 = sha256Hex(text);
  const nlohmann::json recorded = metric(metrics, "trajectory.sha256");
  if (!recorded.is_string() || recorded.get<std::string>().empty())
    throw InputError(where + " has no trajectory (its trajectory stage failed)");
  if (recorded.get<std::string>() != src.trajectory_sha256) {
    throw InputError(trajectory_file.string() + ": not the trajectory of " + where +
                     " (its SHA-256 is " + src.trajectory_sha256 + ", the task's is " +
                     recorded.get<std::string>() + ")");
  }
  const Trajectory trajectory = readTrajectoryCsv(trajectory_file.string(), src.chain.dof());
  // The faces the paths polish: the good path's runs, else the planned tool paths.
  std::vector<int> faces = db.loadGoodPathFaces(task);
  if (faces.empty()) faces = db.loadToolPathFaces(task);
  src.program = buildRobotProgram(trajectory, src.chain, *X_WB, *X_WD, tool.X_FT, tool.X_TC, faces,
                                  ProgramOptions{});
  src.program.name = t.scenario_name;
  src.program.robot = src.robot;
  if (const auto c = db.loadCalibration(task)) src.calibration = c->label;
  src.program.header =
      header(task, t.scenario_name, src.robot, src.trajectory_sha256, src.calibration);
  const Verdict verdict = exportGate(taskEvidence(db, task, metrics));
  src.program.validated = verdict.validated;
  src.program.validation = verdict.text();
  return src;
}

Verdict taskVerdict(Database& db, std::int64_t task) {
  return exportGate(taskEvidence(db, task, db.loadMetrics(task)));
}

LanguageExport exportLanguage(Database& db, const ExportSource& source, Language language,
                              const fs::path& out_dir, bool forced, const fs::path& recorded_dir) {
  LanguageExport e;
  e.language = language;
  e.dir = out_dir / toString(language);
  std::error_code ec;
  if (fs::exists(e.dir, ec) && !fs::is_empty(e.dir, ec)) {
    throw InputError(e.dir.string() + ": the export folder exists and is not empty");
  }
  e.program = writeProgram(language, source.program, source.settings);
  // Written beside its name, read back from disk, published whole.
  const fs::path staging = makeStagingFolder(e.dir);
  nlohmann::json files = nlohmann::json::array();
  std::vector<ExportFile> from_disk;
  try {
    for (const ExportFile& f : e.program.files) {
      {
        std::ofstream out(staging / f.name, std::ios::binary);
        out << f.text;
        if (!out) throw InputError((staging / f.name).string() + ": cannot be written");
      }
      std::ifstream in(staging / f.name, std::ios::binary);
      std::stringstream ss;
      ss << in.rdbuf();
      from_disk.push_back({f.name, ss.str()});
      files.push_back({{"name", f.name}, {"sha256", sha256Hex(ss.str())}});
    }
    const ReadProgram read = readProgram(language, from_disk);
    e.check = verifyExport(language, source.program, read, source.chain, source.settings);
    if (e.check.count_mismatch != 0 || e.check.config_mismatches != 0 ||
        !e.check.ok(1e-6, 1e-6, 1e-6)) {
      std::string problems;
      for (const auto& p : e.check.problems) problems += "\n  " + p;
      throw InputError(std::string(toString(language)) +
                       ": the program read back is not the good path (not recorded):" + problems);
    }
    publishFolder(staging, e.dir);
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
  ExportRow& r = e.row;
  r.language = toString(language);
  const fs::path shown = recorded_dir.empty() ? e.dir : recorded_dir / toString(language);
  r.main_file = (shown / e.program.files.front().name).string();
  r.out_dir = shown.string();
  r.files_json = files.dump();
  r.sha256 = sha256Hex(r.files_json);
  r.created_utc = utcStamp();
  r.validated = source.program.validated;
  r.forced = forced;
  r.calibration = source.calibration;
  r.trajectory_sha256 = source.trajectory_sha256;
  r.points = static_cast<std::int64_t>(e.check.points);
  r.parts = static_cast<std::int64_t>(e.program.parts);
  r.max_pos_err_m = e.check.max_pos_err_m;
  r.max_rot_err_rad = e.check.max_rot_err_rad;
  r.max_joint_err_rad = e.check.max_joint_err_rad;
  r.config_mismatches = static_cast<std::int64_t>(e.check.config_mismatches);
  Database::Transaction tx(db);
  r.id = db.storeExport(source.task, r);
  tx.commit();
  return e;
}

nlohmann::json exportJson(const LanguageExport& e) {
  nlohmann::json files = nlohmann::json::array();
  for (const ExportFile& f : e.program.files) files.push_back((e.dir / f.name).string());
  nlohmann::json j = {{"language", toString(e.language)},
                      {"program", e.program.program_name},
                      {"files", files},
                      {"points", e.check.points},
                      {"lines", e.program.lines},
                      {"parts", e.program.parts},
                      {"max_pos_err_m", e.check.max_pos_err_m},
                      {"max_rot_err_rad", e.check.max_rot_err_rad},
                      {"max_joint_err_rad", e.check.max_joint_err_rad},
                      {"config_mismatches", e.check.config_mismatches},
                      {"validated", e.row.validated},
                      {"forced", e.row.forced},
                      {"sha256", e.row.sha256},
                      {"export_id", e.row.id},
                      {"warnings", e.program.warnings}};
  if (e.check.joint_quantum_rad > 0.0) j["joint_quantum_rad"] = e.check.joint_quantum_rad;
  return j;
}

}  // namespace props
