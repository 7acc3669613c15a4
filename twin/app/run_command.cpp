// props run SCENARIO [--out DIR] [--db FILE] [--substep-hz HZ] [--csv] [--quiet]: the main job,
// the whole pipeline (twin/pipeline): store the job, build the one trajectory, check it for
// collisions, simulate it, draw it, into a new run folder and a task in the database.

#include <algorithm>
#include <iostream>
#include <memory>

#include "twin/app/commands.h"
#include "twin/core/error.h"
#include "twin/db/database.h"
#include "twin/pipeline/pipeline.h"
#include "twin/pipeline/program_export.h"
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

// The end of the run in one screen: the points asked for and polished (per face), the reasons
// the others were left out with what to change, validated or not and why, exported or not.
void reportEnd(const RunContext& ctx, const Verdict& verdict) {
  if (const TrajectoryReport* t = ctx.report<TrajectoryReport>(); t && t->plan) {
    const GoodPathStats& g = *t->plan;
    std::cout << "props run: polish points: " << g.polished << " of " << g.points << " polished ("
              << (g.points ? 100.0 * double(g.polished) / double(g.points) : 100.0)
              << " %); per face (polished/requested):";
    for (const FacePoints& f : t->faces) {
      std::cout << " " << f.face << ": " << f.polished << "/" << f.requested;
    }
    std::cout << "\n";
    const std::size_t shown = std::min<std::size_t>(t->left_out.size(), 3);
    for (std::size_t i = 0; i < shown; ++i) {
      const LeftOutReason& w = t->left_out[i];
      std::cout << "props run: left out: " << w.points << " points, " << w.reason << " (e.g. "
                << w.example << "); to change: " << w.advice << "\n";
    }
    if (t->left_out.size() > shown) {
      std::cout << "props run: left out for " << t->left_out.size() - shown
                << " other reasons: summary.json, the trajectory stage's left_out\n";
    }
  }
  std::cout << "props run: " << (verdict.validated ? "validated" : "NOT validated: ")
            << (verdict.validated ? "" : verdict.text()) << "\n";
  const ExportReport* exports = ctx.report<ExportReport>();
  if (exports) {
    for (const ExportedLanguage& e : exports->languages) {
      std::cout << "props run: exported " << e.language << " (" << e.points << " points, "
                << e.files.size() << " files) into " << (ctx.dir / e.dir).string() << "\n";
    }
  } else {
    std::cout << "props run: not exported"
              << (ctx.job.scenario.outputs.export_languages.empty()
                      ? " (outputs.export names no language)"
                      : "")
              << "\n";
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
  Database db(o.db, /*create=*/false);
  const Verdict verdict = taskVerdict(db, ctx->task);
  reportEnd(*ctx, verdict);
  std::cout << "task " << ctx->task << " in " << o.db << "; wrote "
            << (ctx->dir / "summary.json").string() << "\n";
  // A run that made no validated program is not a success: exit 3, as props simulate and
  // props export do.
  if (!verdict.validated) throw ExitStatus{3};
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
