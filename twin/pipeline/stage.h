#pragma once
// A stage of the run: one step of the job (store the devices, build the trajectory, check it for
// collisions, simulate it, draw it...), with one interface. A stage reads the run so far (the
// job, the trajectory, the reports of the stages before it) and returns its result: a status, a
// note, the report it owns (its entry in summary.json, its metrics, its section of report.html)
// and, for the trajectory stage, the trajectory every later stage follows. Each stage declares
// what it needs and gives (Port), so the pipeline refuses an order that cannot work. Expected
// outcomes (a colliding program, a run that fails validation, nothing to follow) are statuses,
// never exceptions; an exception is bad input or a broken machine, and stops the run with nothing
// published.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "twin/core/enum_names.h"
#include "twin/core/trajectory.h"
#include "twin/pipeline/metric.h"

namespace props {

struct RunContext;
struct ReportPage;

enum class StageStatus { kOk, kFailed, kSkipped, kNotValidated };
template <>
const std::vector<std::pair<StageStatus, const char*>>& enumNames<StageStatus>();
// "ok", "failed", "skipped", "not_validated".
const char* toString(StageStatus status);

// What a stage leaves for the stages after it: the rows it stored with the task, the files it
// wrote, the trajectory. A stage that needs a port runs after the stage that gives it.
enum class Port { kDevices, kCell, kToolPaths, kTrajectory, kCollisionCheck, kPhysicsRun };
template <>
const std::vector<std::pair<Port, const char*>>& enumNames<Port>();
const char* toString(Port port);

// What a stage reports of itself, owned by it: the summary, the metrics, the HTML report and the
// terminal loop over reports and never ask which stage made one.
class StageReport {
 public:
  virtual ~StageReport() = default;
  // Its fields in the stage's entry of summary.json (beside name, status, note and wall_s).
  virtual nlohmann::json json() const { return nlohmann::json::object(); }
  // What it adds to summary.json beside the stages (the physics section).
  virtual void addToSummary(nlohmann::json& summary) const { (void)summary; }
  // Its figures for regression checks (props check, props replay, the task's metric rows).
  virtual std::vector<Metric> metrics() const { return {}; }
  // Its section of report.html.
  virtual void addToPage(ReportPage& page) const { (void)page; }
};

// What a stage says of itself when it ends.
struct StageOutcome {
  StageStatus status = StageStatus::kOk;
  std::string note;  // why it failed or was skipped; empty otherwise
  // False when the stage was skipped because the scenario does not ask for it (no images, no
  // video, no export language): the terminal does not mention it.
  bool asked = true;
};

// A stage's result: its outcome, its report, and what it adds to the run.
struct StageResult {
  StageOutcome outcome;
  std::shared_ptr<const StageReport> report;  // null: nothing to report
  // The trajectory stage's: the one trajectory and the SHA-256 of trajectory.csv.
  std::optional<Trajectory> trajectory;
  std::string trajectory_sha256;

  StageResult() = default;
  StageResult(StageOutcome o) : outcome(std::move(o)) {}  // NOLINT: a bare outcome is a result
  StageResult(StageStatus status, std::string note, bool asked = true)
      : outcome{status, std::move(note), asked} {}
};

class Stage {
 public:
  virtual ~Stage() = default;
  virtual const char* name() const = 0;
  // What it reads of the stages before it, and what it leaves for those after it.
  virtual std::vector<Port> needs() const { return {}; }
  virtual std::vector<Port> gives() const { return {}; }
  // True when the stage follows the run's trajectory: its record then names it
  // (StageRecord::trajectory_sha256).
  virtual bool usesTrajectory() const { return false; }
  // The run so far is read only; what the stage stores goes through run.db (its own
  // transaction) and into run.staging.
  virtual StageResult run(const RunContext& run) = 0;
};

// A stage as it ran: its name, outcome, report, the trajectory it used and its time.
struct StageRecord {
  std::string name;
  StageOutcome outcome;
  std::shared_ptr<const StageReport> report;
  std::string trajectory_sha256;  // empty: the stage did not use the trajectory
  double wall_s = 0.0;
};

}  // namespace props
