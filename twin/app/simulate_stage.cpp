#include "twin/app/simulate_stage.h"

#include <chrono>
#include <ctime>
#include <filesystem>
#include <sstream>

#include <unistd.h>

#include "twin/app/csv.h"
#include "twin/app/report.h"
#include "twin/core/error.h"
#include "twin/db/database.h"

namespace props {
namespace fs = std::filesystem;
namespace {

fs::path runFolder(const Scenario& s, const std::string& out) {
  if (!out.empty()) return fs::path(out);
  const fs::path base = fs::path("results") / "runs" / (s.name + "-sim-" + utcStamp());
  fs::path dir = base;
  for (int k = 2; fs::exists(dir); ++k) dir = base.string() + "-" + std::to_string(k);
  return dir;
}

nlohmann::json segmentJson(const FailedSegment& f) {
  return {{"path", f.path},
          {"pass", f.pass},
          {"first_point", f.first_point},
          {"last_point", f.last_point},
          {"t_begin_s", f.t_begin_s},
          {"t_end_s", f.t_end_s},
          {"samples", f.samples},
          {"reason", f.reason},
          {"worst_force_n", f.worst_force_n},
          {"detail", f.detail}};
}

std::string samplesCsv(const std::vector<RunSample>& samples) {
  std::ostringstream out;
  out << "t_s,path,point,path_index,pass,kind,force_n,spring_force_n,lateral_force_n,"
         "compression_m,contacts,contact_x_m,contact_y_m,contact_z_m,cmd_x_m,cmd_y_m,cmd_z_m,"
         "tcp_x_m,tcp_y_m,tcp_z_m,joint_error_rad\n";
  for (const RunSample& x : samples) {
    const double head[] = {x.t_s};
    out << csvRow(head, 1) << ',' << x.path << ',' << x.point << ',' << x.global_point << ','
        << x.pass << ',' << toString(x.kind) << ',';
    const double v[] = {x.force_n,          x.spring_force_n,  x.lateral_force_n, x.compression_m,
                        double(x.contacts), x.p_W_contact.x(), x.p_W_contact.y(), x.p_W_contact.z(),
                        x.p_WC_cmd.x(),     x.p_WC_cmd.y(),    x.p_WC_cmd.z(),    x.p_WC.x(),
                        x.p_WC.y(),         x.p_WC.z(),        x.joint_error_rad};
    out << csvRow(v, 15) << '\n';
  }
  return out.str();
}

}  // namespace

nlohmann::json runMetricsJson(const RunRecord& rec) {
  const RunValidation& v = rec.validation;
  nlohmann::json failed = nlohmann::json::array();
  for (const FailedSegment& f : v.failed) failed.push_back(segmentJson(f));
  nlohmann::json passes = nlohmann::json::array();
  for (const PassResult& p : v.passes) {
    passes.push_back({{"path", p.path},
                      {"pass", p.pass},
                      {"ok", p.ok},
                      {"samples", p.stats.samples},
                      {"force_mean_n", p.stats.mean_n},
                      {"force_rms_err_n", p.stats.rms_err_n},
                      {"force_max_err_n", p.stats.max_err_n},
                      {"in_band_fraction", p.stats.in_band_fraction()},
                      {"contact_loss_samples", p.stats.contact_loss},
                      {"spring_model_rms_err_n", p.stats.spring_rms_err_n},
                      {"overshoot_n", p.overshoot_n},
                      {"settling_s", p.settling_s},
                      {"stroke_hit", p.stroke_hit}});
  }
  return {{"samples", rec.samples.size()},
          {"substep_s", rec.substep_s},
          {"sim_time_s", rec.sim_time_s},
          {"wall_time_s", rec.wall_time_s},
          {"real_time_factor", rec.real_time_factor},
          {"press_depth_m", rec.press_depth_m},
          {"force_target_n", v.band.target_n},
          {"force_band_n", {v.band.low(), v.band.high()}},
          {"polish_samples", v.stats.samples},
          {"force_mean_n", v.stats.mean_n},
          {"force_rms_err_n", v.stats.rms_err_n},
          {"force_max_err_n", v.stats.max_err_n},
          {"in_band_fraction", v.stats.in_band_fraction()},
          {"contact_loss_samples", v.stats.contact_loss},
          {"spring_model_rms_err_n", v.stats.spring_rms_err_n},
          {"max_joint_tracking_err_rad", v.max_joint_error_rad},
          {"max_tcp_tracking_err_m", v.max_tcp_error_m},
          {"unreachable_paths", rec.skipped_paths},
          {"validated", v.validated},
          {"exportable", v.validated},
          {"failed_segments", failed},
          {"passes", passes}};
}

RunRecord simulateScenario(const Scenario& s, const RobotModel& robot,
                           const TriangleMesh& die_mesh_D, const std::vector<ToolPath>& paths_W,
                           double substep_hz) {
  TriangleMesh die_W = die_mesh_D;
  for (Vec3& v : die_W.vertices) v = s.cell.die.X_WD * v;
  SimulationOptions sim;
  sim.physics.substep_hz = substep_hz;
  sim.band = {s.process.force_target_n, s.process.force_tolerance_n};
  sim.trajectory.default_feed_m_per_s = s.process.feed_rate_m_per_s;
  RunRecord rec = simulateRun(robot, s.cell, die_W, paths_W, sim);
  if (!rec.ok) throw InputError(s.file + ": " + rec.failure);
  return rec;
}

void writeRunFiles(const std::string& folder, const RunRecord& record,
                   const nlohmann::json& metrics) {
  writeFileAtomically((fs::path(folder) / "run.csv").string(), samplesCsv(record.samples));
  writeFileAtomically((fs::path(folder) / "run.json").string(), metrics.dump(2) + "\n");
}

SimulateStageResult runSimulateStage(const Scenario& s, const RobotModel& robot,
                                     const TriangleMesh& die_mesh_D,
                                     const std::vector<ToolPath>& paths_D,
                                     const SimulateStageOptions& options) {
  std::vector<ToolPath> paths_W = paths_D;
  transformToolPaths(paths_W, s.cell.die.X_WD);
  const fs::path dir = runFolder(s, options.out);
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_empty(dir, ec))
    throw InputError(dir.string() + ": the run folder exists and is not empty");

  SimulateStageResult r;
  r.record = simulateScenario(s, robot, die_mesh_D, paths_W, options.substep_hz);
  r.metrics = runMetricsJson(r.record);
  r.validated = r.record.validation.validated;

  // The run folder, filled beside its final name and renamed whole.
  const fs::path staging = makeStagingFolder(dir);
  try {
    writeRunFiles(staging.string(), r.record, r.metrics);
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }

  // The task: devices, the paths as simulated (world frame) and the run, in one transaction.
  try {
    const fs::path db_path(options.db);
    if (db_path.has_parent_path()) fs::create_directories(db_path.parent_path(), ec);
    Database db(options.db);
    Database::Transaction t(db);
    r.task = db.createTask(s, utcStamp());
    db.storeRobot(r.task, robot);
    db.storeTool(r.task, s.cell.tool);
    db.storeDie(r.task, s.cell.die);
    db.storeToolPaths(r.task, paths_W);
    r.run = db.storeRun(r.task, r.record.substep_s, r.record.sim_time_s, r.record.wall_time_s,
                        r.record.samples, r.record.validation, r.metrics.dump());
    db.finishTask(r.task, "complete", utcStamp(), dir.string());
    t.commit();
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
  publishFolder(staging, dir);
  r.run_dir = dir.string();
  r.metrics["task_id"] = r.task;
  r.metrics["run_id"] = r.run;
  r.metrics["run_dir"] = r.run_dir;
  return r;
}

std::string simulateText(const SimulateStageResult& r) {
  const RunRecord& rec = r.record;
  const RunValidation& v = rec.validation;
  std::ostringstream out;
  out << "props simulate: " << rec.samples.size() << " samples at " << 1.0 / rec.substep_s
      << " Hz, " << rec.sim_time_s << " s simulated in " << rec.wall_time_s << " s (x"
      << rec.real_time_factor << ")\n"
      << "force " << v.stats.mean_n << " N mean, " << v.stats.rms_err_n << " N RMS error, "
      << v.stats.max_err_n << " N max error; " << 100.0 * v.stats.in_band_fraction()
      << " % in band [" << v.band.low() << ", " << v.band.high() << "] N; " << v.stats.contact_loss
      << " contact-loss samples; spring model " << v.stats.spring_rms_err_n << " N RMS\n";
  for (const FailedSegment& f : v.failed) {
    if (f.reason == "unreachable") {
      out << "  path " << f.path << ": unreachable: " << f.detail << "\n";
      continue;
    }
    out << "  pass " << f.pass << " of path " << f.path << ": " << f.reason << " at points "
        << f.first_point << ".." << f.last_point << " (t " << f.t_begin_s << ".." << f.t_end_s
        << " s, worst " << f.worst_force_n << " N)\n";
  }
  out << (v.validated ? "validated: exportable" : "NOT validated: not exportable") << "; task "
      << r.task << ", run " << r.run << "; wrote " << r.run_dir << "\n";
  return out.str();
}

}  // namespace props
