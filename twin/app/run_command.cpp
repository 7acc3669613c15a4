// props run SCENARIO [--out DIR] [--db FILE] [--substep-hz HZ] [--csv] [--quiet]: the main job,
// the whole pipeline (twin/pipeline): store the job, build the one trajectory, check it for
// collisions, simulate it, draw it, into a new run folder and a task in the database.

#include <iostream>
#include <memory>

#include "twin/app/commands.h"
#include "twin/pipeline/pipeline.h"
#include "twin/pipeline/reports.h"

namespace props {
namespace {

struct RunArgs {
  std::string scenario;
  RunOptions options;
  bool quiet = false;
};

// What the terminal is told of the stages: every note (paths left out, collisions, a run that
// fails validation, an export refused), but not of the stages the scenario leaves out (images,
// video, an export of no language).
void reportStages(const RunContext& ctx) {
  for (const StageRecord& r : ctx.records) {
    if (r.outcome.note.empty() || !r.outcome.asked) continue;
    std::cerr << "props run: " << r.name << ": " << r.outcome.note << "\n";
  }
}

void runRun(const RunArgs& args) {
  RunOptions o = args.options;
  o.progress = !args.quiet;
  const auto ctx = runPipeline(loadRunJob(args.scenario), o, runStages());
  reportStages(*ctx);
  const RunJob& job = ctx->job;
  std::cout << "props run: " << job.scenario.name << ": " << job.robot.name << " ("
            << job.robot.chain.dof() << " joints), " << job.scenario.cell.parts.size()
            << " parts, tool " << job.scenario.cell.tool.name << "\n";
  if (const ExportReport* exports = ctx->report<ExportReport>()) {
    for (const ExportedLanguage& e : exports->languages) {
      std::cout << "props run: exported " << e.language << " (" << e.points << " points, "
                << e.files.size() << " files) into " << (ctx->dir / e.dir).string() << "\n";
    }
  }
  std::cout << "task " << ctx->task << " in " << o.db << "; wrote "
            << (ctx->dir / "summary.json").string() << "\n";
}

}  // namespace

void addRunCommand(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "Run a scenario: the whole job, into a run folder");
  cmd->add_option("SCENARIO", args->scenario, "The scenario file (.yaml)")->required();
  cmd->add_option(
      "--out", args->options.out,
      "Run folder (default: results/runs/<scenario>-<UTC time>/ under the current folder)");
  cmd->add_option("--db", args->options.db, "The database the task is stored in")
      ->capture_default_str();
  cmd->add_option("--substep-hz", args->options.substep_hz, "Physics substep rate")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--csv", args->options.write_csv, "Also write run.csv (every sample as text)");
  cmd->add_flag("--quiet", args->quiet, "No progress line on the terminal");
  cmd->callback([args] { runRun(*args); });
}

}  // namespace props
