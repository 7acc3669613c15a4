// props db FILE tasks [--json] | show TASK [--json] | export-csv TASK TABLE: browse the database.

#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "twin/app/commands.h"
#include "twin/core/error.h"
#include "twin/db/database.h"
#include "twin/pipeline/program_export.h"

namespace props {
namespace {

struct DbArgs {
  std::vector<std::string> words;  // FILE ACTION [ARGS]
  bool json = false;
};

std::int64_t taskId(const std::string& word) {
  std::size_t used = 0;
  long long id = 0;
  try {
    id = std::stoll(word, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != word.size() || id <= 0)
    throw InputError("TASK: expected a task id (a positive integer), got '" + word + "'");
  return id;
}

// Whether a task's program is validated (the export gate on what its stages stored) and how
// many exports it has; a task that did not complete is not validated.
struct TaskOutcome {
  bool validated = false;
  std::string validation;
  std::size_t exports = 0;
};

TaskOutcome taskOutcome(Database& db, const TaskRow& t) {
  TaskOutcome o;
  const Verdict v = taskVerdict(db, t.id);
  o.validated = t.status == "complete" && v.validated;
  o.validation = t.status == "complete" ? v.text() : "the task is " + t.status;
  o.exports = db.loadExports(t.id).size();
  return o;
}

nlohmann::json taskJson(const TaskRow& t, const TaskOutcome& o) {
  return {{"id", t.id},
          {"validated", o.validated},
          {"validation", o.validation},
          {"exports", o.exports},
          {"scenario", t.scenario_name},
          {"scenario_file", t.scenario_file},
          {"status", t.status},
          {"started_utc", t.started_utc},
          {"finished_utc", t.finished_utc},
          {"run_dir", t.run_dir},
          {"robot_id", t.robot_id},
          {"die_id", t.die_id},
          {"tool_id", t.tool_id},
          {"error", t.error}};
}

void runDb(const DbArgs& args) {
  const auto& w = args.words;
  if (w.size() < 2)
    throw InputError(
        "props db: expected FILE and an action: tasks, show TASK, export-csv TASK TABLE");
  Database db(w[0], /*create=*/false);
  const std::string& action = w[1];
  if (action == "tasks" && w.size() == 2) {
    const auto tasks = db.tasks();
    if (args.json) {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& t : tasks) j.push_back(taskJson(t, taskOutcome(db, t)));
      std::cout << j.dump(2) << "\n";
      return;
    }
    for (const auto& t : tasks) {
      const TaskOutcome o = taskOutcome(db, t);
      std::cout << t.id << "  " << t.status << "  " << (o.validated ? "validated" : "not-validated")
                << "  " << (o.exports ? std::to_string(o.exports) + "-exports" : "not-exported")
                << "  " << t.scenario_name << "  " << t.started_utc << "  "
                << (t.status == "failed" ? t.error : t.run_dir) << "\n";
    }
  } else if (action == "show" && w.size() == 3) {
    const TaskDetail d = db.taskDetail(taskId(w[2]));
    if (args.json) {
      nlohmann::json j = taskJson(d.task, taskOutcome(db, d.task));
      for (const auto& [table, n] : d.row_counts) j["rows"][table] = n;
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::cout << "task " << d.task.id << " (" << d.task.status << "): " << d.task.scenario_name
              << " from " << d.task.scenario_file << "\n  started " << d.task.started_utc
              << ", finished " << d.task.finished_utc << ", run folder " << d.task.run_dir << "\n";
    if (!d.task.error.empty()) std::cout << "  error: " << d.task.error << "\n";
    for (const auto& [table, n] : d.row_counts)
      std::cout << "  " << table << ": " << n << " rows\n";
  } else if (action == "export-csv" && w.size() == 4) {
    db.exportCsv(taskId(w[2]), w[3], std::cout);
  } else {
    throw InputError("props db: unknown action '" + action +
                     "' or wrong arguments (expected: tasks, show TASK, export-csv TASK TABLE)");
  }
}

}  // namespace

void addDbCommand(CLI::App& app) {
  auto args = std::make_shared<DbArgs>();
  CLI::App* cmd = app.add_subcommand(
      "db", "Browse the database: props db FILE tasks | show TASK | export-csv TASK TABLE");
  cmd->add_option("FILE ACTION ARGS", args->words, "The database, the action and its arguments")
      ->required();
  cmd->add_flag("--json", args->json, "Print JSON (tasks, show)");
  cmd->callback([args] { runDb(*args); });
}

}  // namespace props
