// props simulate SCENARIO [--db FILE] [--out DIR] [--substep-hz 1000] [--csv] [--json] [--quiet]:
// the physics twin, the run's pipeline without the collision check and the images (the same
// folder layout and database tables as `props run`). The robot follows the scenario's one
// trajectory in Bullet with the compliant tool, every substep recorded, and the contact force is
// validated pass by pass. Exit 0 when validated, 3 when the run completes but fails validation
// (or the arm can follow no path).

#include <iostream>
#include <memory>

#include "twin/app/commands.h"
#include "twin/core/error.h"
#include "twin/pipeline/pipeline.h"
#include "twin/pipeline/summary.h"

namespace props {
namespace {

struct SimulateArgs {
  std::string scenario;
  RunOptions options;
  bool json = false, quiet = false;
};

void runSimulate(const SimulateArgs& args) {
  RunOptions o = args.options;
  o.folder_tag = "sim";
  o.progress = !args.quiet && !args.json;
  const auto ctx = runPipeline(loadRunJob(args.scenario), o, simulateStages());
  const PhysicsReport* physics = ctx->report<PhysicsReport>();
  if (!physics) {
    // No trajectory to follow: the trajectory stage says why.
    for (const StageRecord& r : ctx->records) {
      if (r.outcome.status == StageStatus::kFailed) {
        std::cerr << "props simulate: " << r.name << ": " << r.outcome.note << "\n";
      }
    }
    throw ExitStatus{3};
  }
  if (args.json) {
    nlohmann::json metrics = runMetricsJson(physics->record);
    metrics["task_id"] = ctx->task;
    metrics["run_id"] = physics->run_id;
    metrics["run_dir"] = ctx->dir.string();
    metrics["trajectory_sha256"] = ctx->trajectory_sha256;
    std::cout << metrics.dump(2) << "\n";
  } else {
    std::cout << physicsText(*physics, ctx->task, ctx->dir);
  }
  if (!physics->record.validation.validated) throw ExitStatus{3};
}

}  // namespace

void addSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate", "Simulate a scenario's tool paths in Bullet and validate the contact force");
  cmd->add_option("SCENARIO", args->scenario, "The scenario file (.yaml)")->required();
  cmd->add_option("--db", args->options.db, "The database the run is stored in")
      ->capture_default_str();
  cmd->add_option("--out", args->options.out,
                  "Run folder (default: results/runs/<scenario>-sim-<UTC time>/)");
  cmd->add_option("--substep-hz", args->options.substep_hz, "Physics substep rate")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--csv", args->options.write_csv, "Also write run.csv (every sample as text)");
  cmd->add_flag("--json", args->json, "Print the run's metrics as one JSON object");
  cmd->add_flag("--quiet", args->quiet, "No progress line on the terminal");
  cmd->callback([args] { runSimulate(*args); });
}

}  // namespace props
