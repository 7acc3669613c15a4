// The trajectory stage: the run's one trajectory, built once from the tool paths (world frame)
// and written as trajectory.csv; every later stage follows it and names it by the file's SHA-256.

#include "twin/core/kinematics.h"
#include "twin/core/sha256.h"
#include "twin/pipeline/report.h"
#include "twin/pipeline/run_context.h"
#include "twin/pipeline/stages.h"
#include "twin/pipeline/trajectory_file.h"

namespace props {

TrajectoryOptions trajectoryOptions(const Scenario& s) {
  TrajectoryOptions o;
  o.default_feed_m_per_s = s.process.feed_rate_m_per_s;
  o.press_depth_m = s.cell.tool.compliance.pressDepthFor(s.process.force_target_n);
  return o;
}

Trajectory jobTrajectory(const RunJob& job) {
  return buildTrajectory(job.robot, job.scenario.cell, job.paths_W, midRange(job.robot.chain),
                         trajectoryOptions(job.scenario));
}

namespace {

class TrajectoryStage final : public Stage {
 public:
  const char* name() const override { return "trajectory"; }
  bool usesTrajectory() const override { return true; }

  StageOutcome run(RunContext& ctx) override {
    const RunJob& job = ctx.job;
    if (ctx.progress) ctx.progress->update("trajectory", 0.0);
    ctx.trajectory = jobTrajectory(job);
    const Trajectory& t = *ctx.trajectory;
    TrajectoryReport r;
    r.knots = t.knots.size();
    r.duration_s = t.duration_s();
    r.press_depth_m = trajectoryOptions(job.scenario).press_depth_m;
    r.skipped = t.skipped;
    r.failure = t.failure;
    ctx.trajectory_report = r;
    if (!t.ok) return {StageStatus::kFailed, t.failure};
    const std::string csv = trajectoryCsv(t, job.robot.chain.dof());
    ctx.trajectory_sha256 = sha256Hex(csv);
    writeFileAtomically((ctx.staging / r.file).string(), csv);
    StageOutcome out;
    if (!t.skipped.empty()) {
      out.note = std::to_string(t.skipped.size()) + " of " + std::to_string(job.paths_W.size()) +
                 " paths cannot be followed and are left out";
    }
    return out;
  }
};

}  // namespace

std::unique_ptr<Stage> makeTrajectoryStage() {
  return std::make_unique<TrajectoryStage>();
}

}  // namespace props
