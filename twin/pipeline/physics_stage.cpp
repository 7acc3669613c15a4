// The physics stage: the run's trajectory followed in Bullet with the compliant tool at the run's
// substep, every substep recorded and the contact force validated pass by pass. The run is stored
// with the task; run.samples (and run.csv on request) and run.json go into the folder. A run that
// fails validation is a result (not_validated: the export gate), not an error.

#include <set>
#include <sstream>

#include "twin/cad/die_model.h"
#include "twin/core/contact_surface.h"
#include "twin/core/error.h"
#include "twin/db/database.h"
#include "twin/db/sample_codec.h"
#include "twin/files/atomic_file.h"
#include "twin/pipeline/report.h"
#include "twin/pipeline/run_context.h"
#include "twin/pipeline/run_report.h"
#include "twin/pipeline/stages.h"
#include "twin/pipeline/summary.h"

namespace props {

std::vector<std::string> PhysicsReport::files() const {
  std::vector<std::string> out = {samples_file, "run.json"};
  if (wrote_csv) out.push_back("run.csv");
  return out;
}

nlohmann::json PhysicsReport::json() const {
  return {{"run_id", run_id},
          {"samples", record.samples.size()},
          {"validated", record.validation.validated},
          {"failed_segments", record.validation.failed.size()},
          {"files", files()}};
}

void PhysicsReport::addToSummary(nlohmann::json& summary) const {
  nlohmann::json physics = runMetricsJson(record);
  physics.erase("passes");  // in run.json
  physics["run_id"] = run_id;
  physics["files"] = files();
  summary["physics"] = physics;
}

std::vector<Metric> PhysicsReport::metrics() const {
  const RunValidation& v = record.validation;
  return {exactMetric("contact.validated", v.validated),
          exactMetric("contact.polish_samples", v.stats.samples),
          toleranceMetric("contact.force_mean_n", v.stats.mean_n, 0.05, 0.0, Better::kNone),
          toleranceMetric("contact.force_rms_err_n", v.stats.rms_err_n, 0.05, 0.02, Better::kLower),
          toleranceMetric("contact.force_max_err_n", v.stats.max_err_n, 0.5, 0.05, Better::kLower),
          toleranceMetric("contact.in_band_fraction", v.stats.in_band_fraction(), 1e-3, 0.0,
                          Better::kHigher),
          toleranceMetric("contact.contact_loss_samples", v.stats.contact_loss, 2.0, 0.0,
                          Better::kLower),
          toleranceMetric("contact.failed_segments", static_cast<double>(v.failed.size()), 0.0, 0.0,
                          Better::kLower),
          toleranceMetric("contact.spring_model_rms_err_n", v.stats.spring_rms_err_n, 0.05, 0.02,
                          Better::kLower),
          toleranceMetric("contact.max_joint_tracking_err_rad", v.max_joint_error_rad, 1e-5, 0.1,
                          Better::kLower),
          toleranceMetric("contact.max_tcp_tracking_err_m", v.max_tcp_error_m, 1e-5, 0.1,
                          Better::kLower)};
}

// The force and the tracking: the band, each polished path's force chart, the failed segments in
// words, the tracking errors.
void PhysicsReport::addToPage(ReportPage& page) const {
  const RunRecord& rec = record;
  const RunValidation& v = rec.validation;
  std::ostringstream& body = page.body;
  body << "<h2>Contact force</h2>\n<p>Band " << reportNumber(v.band.low()) << " to "
       << reportNumber(v.band.high()) << " N; " << v.failed.size() << " failed segments; "
       << (v.validated ? "validated" : "not validated") << ". Contact: " << html(rec.contact_model)
       << ".";
  if (const PassResult* worst = largestPassShift(v)) {
    body << " The force moved by up to " << reportNumber(worst->stats.mean_n - v.band.target_n)
         << " N from its target over a pass (path " << worst->path << " pass " << worst->pass
         << ")";
  }
  body << "; " << v.blips.size() << " blips shorter than the tool's time constant ("
       << reportNumber(1e3 * v.band.min_excursion_s)
       << " ms) and within twice the tolerance.</p>\n";
  std::set<int> paths;
  for (const RunSample& s : rec.samples) {
    if (s.kind == MoveKind::kPolish) paths.insert(s.path);
  }
  body << "<div class=\"plots\">\n";
  for (const int p : paths) {
    const std::string f = page.png("force_path" + std::to_string(p) + ".png",
                                   forcePlot(rec.samples, v.band, v.failed, p, 720, 300));
    body << "<img src=\"" << f << "\" alt=\"contact force, path " << p << "\">\n";
  }
  body << "</div>\n";
  if (!v.failed.empty()) {
    body << "<table><tr><th>path</th><th>pass</th><th>t (s)</th><th>samples</th><th>reason</th>"
            "<th>worst (N)</th><th>what it means</th></tr>\n";
    for (const FailedSegment& f : v.failed) {
      body << "<tr><td>" << f.path << "</td><td>" << f.pass << "</td><td>"
           << reportNumber(f.t_begin_s, 6) << "</td><td>" << f.samples << "</td><td>"
           << html(f.reason) << "</td><td>" << reportNumber(f.worst_force_n) << "</td><td>"
           << html(explain(f, v.band)) << "</td></tr>\n";
    }
    body << "</table>\n";
  }
  const std::string f = page.png("tracking.png", trackingPlot(rec.samples));
  body << "<h2>Tracking</h2>\n<img src=\"" << f << "\" alt=\"tracking errors\">\n";
}

namespace {

// The simulated world of a run: the die where it stands in it (planned, or moved by
// physics.die_error), its exact faces for a ball tip (with the bump of physics.bump), the robot
// (the planned one, or the real cell's: physics.robot_urdf), and the faults in words.
struct SimulatedWorld {
  Iso3 X_WDsim = Iso3::Identity();
  std::unique_ptr<ContactSurface> exact;  // null: the tip meets the die's mesh
  const RobotModel* robot = nullptr;
  nlohmann::json faults = nlohmann::json::object();
};

// The polish point `seq` (over every path, toolpath.csv's order) in the die frame.
Vec3 pointInDie(const RunJob& job, int seq) {
  for (const ToolPath& path : job.paths_W) {
    for (const ToolPathPoint& pt : path.points) {
      if (seq-- == 0) return job.scenario.cell.die.X_WD.inverse() * pt.p_P;
    }
  }
  PROPS_DEMAND(false);  // loadRunJob has checked it
  return Vec3::Zero();
}

SimulatedWorld simulatedWorld(const RunJob& job) {
  const Scenario& s = job.scenario;
  const PhysicsFaults& faults = s.physics;
  SimulatedWorld w;
  w.X_WDsim = s.cell.die.X_WD * faults.X_D_Dsim;
  // A ball tip meets the die's exact faces (every face: it may touch one it does not polish).
  const DieModel& die = job.die;
  if (die.shape && s.cell.tool.tip_shape == TipShape::kSphere) {
    std::vector<int> all(die.faces.size());
    for (std::size_t f = 0; f < all.size(); ++f) all[f] = static_cast<int>(f);
    w.exact =
        std::make_unique<ContactSurface>(dieFacePatches(die, all), die.mesh, die.faces, w.X_WDsim);
  }
  if (faults.die_error) {
    const Vec3 xyz = faults.X_D_Dsim.translation();
    const double angle = Eigen::AngleAxisd(faults.X_D_Dsim.linear()).angle();
    w.faults["die_error"] = {{"xyz_m", {xyz.x(), xyz.y(), xyz.z()}},
                             {"rotation_deg", angle * 180.0 / M_PI}};
  }
  if (faults.bump) {
    // loadRunJob has checked it: a ball tip, an exact die, a point the paths have.
    PROPS_DEMAND(w.exact);
    const Vec3 at_D =
        faults.bump_point >= 0 ? pointInDie(job, faults.bump_point) : faults.bump_at_D;
    w.exact->setBump({w.X_WDsim * at_D, faults.bump_height_m, faults.bump_radius_m});
    w.faults["bump"] = {{"at_die_m", {at_D.x(), at_D.y(), at_D.z()}},
                        {"point", faults.bump_point},
                        {"height_m", faults.bump_height_m},
                        {"radius_m", faults.bump_radius_m}};
  }
  w.robot = job.physics_robot ? &*job.physics_robot : &job.robot;
  if (job.physics_robot) w.faults["robot_urdf"] = s.physics.robot_urdf;
  return w;
}

// The run's simulation options: the substep, the force band and the tool's time constant (an
// excursion shorter than it is a blip, see ForceBand), the progress line.
SimulationOptions simulationOptions(const RunContext& ctx) {
  const Scenario& s = ctx.job.scenario;
  SimulationOptions o;
  o.physics.substep_hz = ctx.options.substep_hz;
  o.band = {s.process.force_target_n, s.process.force_tolerance_n};
  const Compliance& c = s.cell.tool.compliance;
  o.band.min_excursion_s = c.damping_n_s_per_m / c.stiffness_n_per_m;
  if (ctx.progress) o.progress = [&ctx](double f) { ctx.progress->update("physics", f); };
  return o;
}

// The run stored with the task (one transaction) and written into the folder: run.samples (the
// database's blocks, encoded once), run.json with the faults, run.csv on request.
void storeRun(const RunContext& ctx, const nlohmann::json& faults, PhysicsReport& r) {
  nlohmann::json metrics = runMetricsJson(r.record);
  metrics["faults"] = faults;  // none: empty
  const std::vector<SampleBlock> blocks = encodeSampleBlocks(r.record.samples, r.record.substep_s);
  {
    Database::Transaction t(*ctx.db);
    const RunRecord& rec = r.record;
    r.run_id = ctx.db->storeRun(ctx.task, rec.substep_s, rec.sim_time_s, rec.wall_time_s, blocks,
                                rec.validation, metrics.dump());
    t.commit();
  }
  writeFileAtomically((ctx.staging / r.samples_file).string(), sampleFile(blocks));
  writeFileAtomically((ctx.staging / "run.json").string(), metrics.dump(2) + "\n");
  if (ctx.options.write_csv) {
    writeFileAtomically((ctx.staging / "run.csv").string(), samplesCsv(r.record.samples));
    r.wrote_csv = true;
  }
}

class PhysicsStage final : public Stage {
 public:
  const char* name() const override { return "physics"; }
  std::vector<Port> needs() const override { return {Port::kTrajectory}; }
  std::vector<Port> gives() const override { return {Port::kPhysicsRun}; }
  bool usesTrajectory() const override { return true; }

  StageResult run(const RunContext& ctx) override {
    const Trajectory* traj = ctx.followable();
    if (!traj) return {StageStatus::kSkipped, "no trajectory: the arm can follow no path"};
    const Scenario& s = ctx.job.scenario;
    SimulationOptions o = simulationOptions(ctx);
    const SimulatedWorld world = simulatedWorld(ctx.job);
    o.exact_surface = world.exact.get();
    const TrajectoryOptions topt = trajectoryOptions(s);
    auto report = std::make_shared<PhysicsReport>();
    PhysicsReport& r = *report;
    r.record = simulateTrajectory(
        *world.robot, s.cell, transformedMesh(ctx.job.die.mesh, world.X_WDsim), *traj,
        topt.press_depth_m, fastestFeed(ctx.job.paths_W, topt.default_feed_m_per_s), o);
    if (!r.record.ok) return {StageStatus::kFailed, r.record.failure};
    storeRun(ctx, world.faults, r);
    StageResult result;
    if (!r.record.validation.validated) {
      result.outcome = {
          StageStatus::kNotValidated,
          std::to_string(r.record.validation.failed.size()) + " failed segments: not exportable"};
    }
    result.report = std::move(report);
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> makePhysicsStage() {
  return std::make_unique<PhysicsStage>();
}

}  // namespace props
