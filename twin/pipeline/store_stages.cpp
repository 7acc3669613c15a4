// The stages that store the job in the database before anything is simulated: the devices, the
// cell and the tool paths, each in one transaction (a failed stage rolls back).

#include <algorithm>

#include "twin/db/database.h"
#include "twin/pipeline/reports.h"
#include "twin/pipeline/run_context.h"
#include "twin/pipeline/stages.h"

namespace props {

std::vector<Metric> ToolPathsReport::metrics() const {
  return {exactMetric("path.points", stats.points),
          exactMetric("path.polish_points", stats.polish_points),
          exactMetric("path.passes", stats.passes),
          exactMetric("path.coverage_min_face", coverage_min_face),
          exactMetric("path.length_m", stats.length_m)};
}

namespace {

class DevicesStage final : public Stage {
 public:
  const char* name() const override { return "devices"; }
  std::vector<Port> gives() const override { return {Port::kDevices}; }
  StageResult run(const RunContext& ctx) override {
    Database::Transaction t(*ctx.db);
    ctx.db->storeRobot(ctx.task, ctx.job.robot);
    if (ctx.job.calibration) ctx.db->storeCalibration(ctx.task, *ctx.job.calibration);
    ctx.db->storeExportSettings(ctx.task, ctx.job.scenario.cell.robot.inform_pulses_per_deg);
    ctx.db->storeTool(ctx.task, ctx.job.scenario.cell.tool);
    const std::int64_t die_id = ctx.db->storeDie(ctx.task, ctx.job.scenario.cell.die);
    ctx.db->storeDieGeometry(die_id, ctx.job.die);
    t.commit();
    return {};
  }
};

class CellStage final : public Stage {
 public:
  const char* name() const override { return "cell"; }
  std::vector<Port> gives() const override { return {Port::kCell}; }
  StageResult run(const RunContext& ctx) override {
    Database::Transaction t(*ctx.db);
    ctx.db->storeCell(ctx.task, ctx.job.scenario);
    t.commit();
    return {};
  }
};

class ToolPathsStage final : public Stage {
 public:
  const char* name() const override { return "toolpaths"; }
  std::vector<Port> gives() const override { return {Port::kToolPaths}; }
  StageResult run(const RunContext& ctx) override {
    Database::Transaction t(*ctx.db);
    ctx.db->storeToolPaths(ctx.task, ctx.job.paths_W);
    t.commit();
    auto report = std::make_shared<ToolPathsReport>();
    report->stats = ctx.job.path_stats;
    for (double c : ctx.job.coverage)
      report->coverage_min_face = std::min(report->coverage_min_face, c);
    StageResult result;
    result.report = std::move(report);
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> makeDevicesStage() {
  return std::make_unique<DevicesStage>();
}
std::unique_ptr<Stage> makeCellStage() {
  return std::make_unique<CellStage>();
}
std::unique_ptr<Stage> makeToolPathsStage() {
  return std::make_unique<ToolPathsStage>();
}

}  // namespace props
