// props export RUN_DIR|--task N [--db FILE] --lang nachi|krl|rapid|fanuc|inform|urscript|all
//   --out DIR [--json] [--force] [--pulses-per-deg P1,...,PN]: the run's program in controller
// languages (twin/export), only from a validated run (exit 3 otherwise, naming what failed;
// --force writes it marked NOT VALIDATED), each language read back and proved
// (twin/pipeline/program_export.h).

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "twin/app/commands.h"
#include "twin/core/error.h"
#include "twin/core/input_file.h"
#include "twin/pipeline/program_export.h"

namespace props {
namespace {

namespace fs = std::filesystem;

struct ExportArgs {
  std::string run_dir, db, lang, out;
  std::int64_t task = 0;
  bool json = false, force = false;
  std::vector<double> pulses_per_deg;
};

nlohmann::json readJson(const fs::path& file) {
  const std::string text = readInputFile(file.string(), "summary file");
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(file.string() + ": not a JSON object");
  return j;
}

std::vector<Language> languages(const std::string& list) {
  std::vector<Language> out;
  if (list == "all") return allLanguages();
  std::size_t i = 0;
  while (i <= list.size()) {
    const std::size_t j = std::min(list.find(',', i), list.size());
    const std::string name = list.substr(i, j - i);
    i = j + 1;
    Language l;
    if (!languageFrom(name, l)) {
      throw InputError("--lang '" + name + "': expected " + languageNameList(" or ") +
                       " or all (or a comma-separated list)");
    }
    if (std::find(out.begin(), out.end(), l) == out.end()) out.push_back(l);
  }
  return out;
}

void runExport(const ExportArgs& args) {
  if (args.run_dir.empty() == (args.task == 0)) {
    throw InputError("give a run folder or --task N, not both");
  }
  const std::vector<Language> langs = languages(args.lang);
  // The task, its database and its run folder.
  fs::path run_dir(args.run_dir);
  std::string db_path = args.db;
  std::int64_t task = args.task;
  if (!args.run_dir.empty()) {
    if (!fs::is_directory(run_dir)) throw InputError(args.run_dir + ": not a run folder");
    const nlohmann::json summary = readJson(run_dir / "summary.json");
    if (!summary.contains("task_id") || !summary["task_id"].is_number_integer()) {
      throw InputError((run_dir / "summary.json").string() + ": no task_id");
    }
    task = summary["task_id"].get<std::int64_t>();
    if (db_path.empty() && summary.contains("database") && summary["database"].is_string()) {
      db_path = summary["database"].get<std::string>();
    }
  }
  if (db_path.empty()) db_path = "results/props.db";
  if (!fs::is_regular_file(db_path)) throw InputError(db_path + ": no such database");
  Database db(db_path, false);
  if (args.run_dir.empty()) {
    const TaskDetail d = db.taskDetail(task);
    if (d.task.run_dir.empty()) {
      throw InputError(db_path + ": task " + std::to_string(task) +
                       " has no run folder (it did not complete)");
    }
    run_dir = d.task.run_dir;
  }
  // Pulses per degree: the flag's, else the task's (robot.export, stored by its devices stage);
  // a task stored before the database held them (schema 10): as its summary.json recorded them.
  std::vector<double> ppd = args.pulses_per_deg;
  if (ppd.empty() && !db.loadExportSettings(task) &&
      fs::is_regular_file(run_dir / "summary.json")) {
    const nlohmann::json s = readJson(run_dir / "summary.json");
    const auto* p = s.contains("scenario") ? &s["scenario"] : nullptr;
    if (p && p->contains("robot") && (*p)["robot"].contains("export")) {
      ppd = (*p)["robot"]["export"].value("inform_pulses_per_deg", std::vector<double>{});
    }
  }
  ExportSource src = exportSourceFromTask(db, task, run_dir / "trajectory.csv", ppd);
  if (!src.program.validated && !args.force) {
    std::cerr << "props export: task " << task << " is not validated: " << src.program.validation
              << "; nothing written (--force writes the program marked NOT VALIDATED)\n";
    throw ExitStatus{3};
  }
  nlohmann::json out = {{"task", task},
                        {"database", db_path},
                        {"validated", src.program.validated},
                        {"validation", src.program.validation},
                        {"trajectory_sha256", src.trajectory_sha256},
                        {"calibration", src.calibration}};
  nlohmann::json per = nlohmann::json::object();
  for (Language lang : langs) {
    const LanguageExport e = exportLanguage(db, src, lang, args.out, args.force);
    per[toString(lang)] = exportJson(e);
    if (!args.json) {
      std::cout << "props export: " << toString(lang) << ": " << e.program.files.size()
                << " files in " << e.dir.string() << ", " << e.check.points << " points, "
                << e.program.lines << " lines, " << e.program.parts
                << " parts; read back: " << e.check.max_pos_err_m << " m, "
                << e.check.max_rot_err_rad << " rad, joints " << e.check.max_joint_err_rad
                << " rad, " << e.check.config_mismatches << " configuration mismatches"
                << (src.program.validated ? "" : "; NOT VALIDATED") << "\n";
      for (const std::string& w : e.program.warnings) {
        std::cerr << "props export: warning: " << toString(lang) << ": " << w << "\n";
      }
    }
  }
  out["languages"] = per;
  if (args.json) std::cout << out.dump(2) << "\n";
}

}  // namespace

void addExportCommand(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export", "The run's program in controller languages, only from a validated run");
  cmd->add_option("RUN_DIR", args->run_dir, "The run folder (or --task)");
  cmd->add_option("--task", args->task, "The task in the database (its run folder's trajectory)");
  cmd->add_option("--db", args->db, "The database (default: the run's, else results/props.db)");
  cmd->add_option("--lang", args->lang, languageNameList() + ", all, or a comma-separated list")
      ->required();
  cmd->add_option("--out", args->out, "The folder to write into (a folder per language)")
      ->required();
  cmd->add_flag("--json", args->json, "Print the figures as JSON");
  cmd->add_flag("--force", args->force,
                "Export a run that is not validated, marked NOT VALIDATED in every file and row");
  cmd->add_option("--pulses-per-deg", args->pulses_per_deg,
                  "INFORM: pulses per degree of each axis (default: the scenario's "
                  "robot.export.inform_pulses_per_deg, else 1000)")
      ->delimiter(',');
  cmd->callback([args] { runExport(*args); });
}

}  // namespace props
