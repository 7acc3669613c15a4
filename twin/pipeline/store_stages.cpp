// The stages that store the job in the database before anything is simulated: the devices, the
// cell and the tool paths, each in one transaction (a failed stage rolls back).

#include "twin/db/database.h"
#include "twin/pipeline/run_context.h"
#include "twin/pipeline/stages.h"

namespace props {
namespace {

class DevicesStage final : public Stage {
 public:
  const char* name() const override { return "devices"; }
  StageOutcome run(RunContext& ctx) override {
    Database::Transaction t(*ctx.db);
    ctx.db->storeRobot(ctx.task, ctx.job.robot);
    if (ctx.job.calibration) ctx.db->storeCalibration(ctx.task, *ctx.job.calibration);
    ctx.db->storeTool(ctx.task, ctx.job.scenario.cell.tool);
    ctx.die_id = ctx.db->storeDie(ctx.task, ctx.job.scenario.cell.die);
    ctx.db->storeDieGeometry(ctx.die_id, ctx.job.die);
    t.commit();
    return {};
  }
};

class CellStage final : public Stage {
 public:
  const char* name() const override { return "cell"; }
  StageOutcome run(RunContext& ctx) override {
    Database::Transaction t(*ctx.db);
    ctx.db->storeCell(ctx.task, ctx.job.scenario);
    t.commit();
    return {};
  }
};

class ToolPathsStage final : public Stage {
 public:
  const char* name() const override { return "toolpaths"; }
  StageOutcome run(RunContext& ctx) override {
    Database::Transaction t(*ctx.db);
    ctx.db->storeToolPaths(ctx.task, ctx.job.paths_W);
    t.commit();
    return {};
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
