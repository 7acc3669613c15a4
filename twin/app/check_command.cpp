// props check SCENARIO [--baseline FILE] [--update] [--json] [--out DIR] [--db FILE]: the
// scenario run and its metrics compared with a baseline (scenarios/baselines/<name>.json beside
// the scenario); exit 4 on a regression, with a table naming metric, baseline, now, tolerance.
// props replay RUN_DIR [--out DIR] [--db FILE] [--json]: the run made again from what it
// recorded (inputs.json, metrics.json) and compared with it; a changed input file is named and
// the run is not made.

#include <filesystem>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "twin/app/commands.h"
#include "twin/core/error.h"
#include "twin/files/atomic_file.h"
#include "twin/pipeline/metrics.h"
#include "twin/pipeline/pipeline.h"
#include "twin/pipeline/replay.h"
#include "twin/pipeline/report.h"

namespace props {
namespace {

namespace fs = std::filesystem;

struct CheckArgs {
  std::string scenario, baseline;
  bool update = false, json = false;
  RunOptions options;
};

struct ReplayArgs {
  std::string run_dir;
  bool json = false;
  RunOptions options;
};

fs::path defaultBaseline(const Scenario& s) {
  return fs::path(s.file).parent_path() / "baselines" / (s.name + ".json");
}

// Metrics of the new run keep the baseline's stated tolerances and directions.
void keepTolerances(std::vector<Metric>& now, const std::vector<Metric>& old) {
  for (Metric& m : now) {
    for (const Metric& o : old) {
      if (o.name == m.name && !o.exact && !m.exact) {
        m.abs_tol = o.abs_tol;
        m.rel_tol = o.rel_tol;
        m.better = o.better;
      }
    }
  }
}

int count(const std::vector<MetricVerdict>& v, MetricStatus s) {
  int n = 0;
  for (const MetricVerdict& x : v) n += x.status == s;
  return n;
}

void runCheck(const CheckArgs& args) {
  RunJob job = loadRunJob(args.scenario);
  const fs::path baseline =
      args.baseline.empty() ? defaultBaseline(job.scenario) : fs::path(args.baseline);
  std::error_code ec;
  const bool have = fs::exists(baseline, ec);
  if (!args.update && !have) {
    throw InputError(baseline.string() + ": no baseline for scenario '" + job.scenario.name +
                     "'; props check " + args.scenario + " --update writes one");
  }
  const std::vector<Metric> old = have ? readMetricsFile(baseline.string()) : std::vector<Metric>{};
  RunOptions o = args.options;
  o.progress = false;
  if (o.folder_tag.empty()) o.folder_tag = "check";
  const std::string name = job.scenario.name;
  const auto ctx = runPipeline(std::move(job), o, checkStages());
  std::vector<Metric> now = runMetrics(*ctx);
  keepTolerances(now, old);
  const std::vector<MetricVerdict> verdicts = compareMetrics(old, now);
  if (args.update) {
    fs::create_directories(baseline.parent_path(), ec);
    writeFileAtomically(baseline.string(), metricsFileJson(name, now).dump(2) + "\n");
    if (args.json) {
      std::cout << nlohmann::json({{"scenario", name},
                                   {"baseline", baseline.string()},
                                   {"updated", true},
                                   {"run_dir", ctx->dir.string()},
                                   {"metrics", verdictsJson(verdicts)}})
                       .dump(2)
                << "\n";
      return;
    }
    std::cout << "props check: " << name << ": wrote " << baseline.string() << " (" << now.size()
              << " metrics)\n";
    if (have) std::cout << verdictTable(verdicts, false);
    return;
  }
  const bool regressed = anyRegression(verdicts);
  if (args.json) {
    std::cout << nlohmann::json({{"scenario", name},
                                 {"baseline", baseline.string()},
                                 {"run_dir", ctx->dir.string()},
                                 {"holds", count(verdicts, MetricStatus::kHolds)},
                                 {"improved", count(verdicts, MetricStatus::kImproved)},
                                 {"regressed", count(verdicts, MetricStatus::kRegressed)},
                                 {"missing", count(verdicts, MetricStatus::kMissing)},
                                 {"new", count(verdicts, MetricStatus::kNew)},
                                 {"regression", regressed},
                                 {"metrics", verdictsJson(verdicts)}})
                     .dump(2)
              << "\n";
  } else {
    std::cout << "props check: " << name << " against " << baseline.string() << ": "
              << count(verdicts, MetricStatus::kHolds) << " hold, "
              << count(verdicts, MetricStatus::kImproved) << " improved, "
              << count(verdicts, MetricStatus::kRegressed) << " regressed, "
              << count(verdicts, MetricStatus::kMissing) << " missing, "
              << count(verdicts, MetricStatus::kNew) << " new\n";
    if (verdicts.size() != static_cast<std::size_t>(count(verdicts, MetricStatus::kHolds))) {
      std::cout << verdictTable(verdicts, false);
    }
    if (count(verdicts, MetricStatus::kImproved) + count(verdicts, MetricStatus::kNew) > 0 &&
        !regressed) {
      std::cout << "(props check " << args.scenario << " --update takes the improvements into "
                << "the baseline)\n";
    }
  }
  if (regressed) throw ExitStatus{4};
}

void runReplay(const ReplayArgs& args) {
  const fs::path dir(args.run_dir);
  if (!fs::is_directory(dir)) throw InputError(args.run_dir + ": not a run folder");
  const RecordedInputs rec = readInputsFile((dir / "inputs.json").string());
  const std::vector<Metric> recorded = readMetricsFile((dir / "metrics.json").string());
  const std::vector<std::string> changed = changedInputs(rec.files);
  if (!changed.empty()) {
    std::string text = args.run_dir + ": " + std::to_string(changed.size()) +
                       " of the run's input files are not as they were, so it is not replayed:";
    for (const std::string& c : changed) text += "\n  " + c;
    throw InputError(text);
  }
  if (rec.props_version != PROPS_VERSION) {
    std::cerr << "props replay: the run was made by props " << rec.props_version << ", this is "
              << PROPS_VERSION << "\n";
  }
  RunOptions o = args.options;
  o.progress = false;
  if (o.folder_tag.empty()) o.folder_tag = "replay";
  const auto ctx = runPipeline(loadRunJob(rec.scenario_file), o, checkStages());
  const std::vector<MetricVerdict> verdicts = compareMetrics(recorded, runMetrics(*ctx));
  // A replay is the same run: any move beyond the tolerance, either way, is a difference.
  const int differ = static_cast<int>(verdicts.size()) - count(verdicts, MetricStatus::kHolds) -
                     count(verdicts, MetricStatus::kNew);
  if (args.json) {
    std::cout << nlohmann::json({{"run_dir", args.run_dir},
                                 {"replay_dir", ctx->dir.string()},
                                 {"inputs", rec.files.size()},
                                 {"same", differ == 0},
                                 {"differ", differ},
                                 {"metrics", verdictsJson(verdicts)}})
                     .dump(2)
              << "\n";
  } else {
    std::cout << "props replay: " << args.run_dir << " made again in " << ctx->dir.string() << ": "
              << rec.files.size() << " input files as they were; "
              << (differ == 0 ? "every metric the same"
                              : std::to_string(differ) + " metrics differ")
              << "\n";
    if (differ > 0) std::cout << verdictTable(verdicts, false);
  }
  if (differ > 0) throw ExitStatus{4};
}

void addRunFolderOptions(CLI::App* cmd, RunOptions& o) {
  cmd->add_option("--out", o.out, "Run folder of the new run (default: results/runs/...)");
  cmd->add_option("--db", o.db, "The database the task is stored in")->capture_default_str();
}

}  // namespace

void addCheckCommand(CLI::App& app) {
  auto args = std::make_shared<CheckArgs>();
  CLI::App* cmd = app.add_subcommand(
      "check", "Run a scenario and compare its metrics with a baseline (exit 4 on a regression)");
  cmd->add_option("SCENARIO", args->scenario, "The scenario file (.yaml)")->required();
  cmd->add_option("--baseline", args->baseline,
                  "Baseline file (default: baselines/<scenario name>.json beside the scenario)");
  cmd->add_flag("--update", args->update, "Write the run's metrics as the baseline");
  cmd->add_flag("--json", args->json, "Print JSON");
  addRunFolderOptions(cmd, args->options);
  cmd->callback([args] { runCheck(*args); });
}

void addReplayCommand(CLI::App& app) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* cmd = app.add_subcommand(
      "replay", "Make a recorded run again from its inputs and compare (exit 4 on a difference)");
  cmd->add_option("RUN_DIR", args->run_dir, "The run folder")->required();
  cmd->add_flag("--json", args->json, "Print JSON");
  addRunFolderOptions(cmd, args->options);
  cmd->callback([args] { runReplay(*args); });
}

}  // namespace props
