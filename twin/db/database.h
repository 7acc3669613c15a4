#pragma once
// The repository: typed store and load of each aggregate in the SQLite database. No SQL lives
// anywhere else; every statement is prepared and bound. Each pipeline stage writes inside one
// Transaction: a stage that fails (or a process that dies) leaves the database as it was.

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "twin/core/die.h"
#include "twin/core/force_run.h"
#include "twin/core/robot.h"
#include "twin/core/scenario.h"
#include "twin/core/tool_path.h"
#include "twin/core/trajectory.h"
#include "twin/db/sample_codec.h"

struct sqlite3;

namespace props {

// One polish point's mark (planners/good_path.h): 0 free, 1 colliding at every orientation
// tried, 2 unreachable.
struct CollisionMarkRow {
  int face = 0, pass = 0, idx = 0;  // idx: the point's index over every planned path
  Vec3 p_W = Vec3::Zero();
  int mark = 0;
  std::string reason;
  double tilt_rad = 0.0;  // free: how far the chosen axis leans from the planned one
};

// One export of a task's program in one language (props export).
struct ExportRow {
  std::int64_t id = 0;
  std::string language, main_file, out_dir, files_json, sha256, created_utc;
  std::string calibration = "none", trajectory_sha256;
  bool validated = false, forced = false;
  std::int64_t points = 0, parts = 0, config_mismatches = 0;
  double max_pos_err_m = 0.0, max_rot_err_rad = 0.0, max_joint_err_rad = 0.0;
};

// The calibration a task was planned with (schema 8): the robot's and the die's, either may be
// absent (an empty report).
struct CalibrationRow {
  std::string robot_report, robot_urdf, robot_urdf_sha256;
  double robot_rms_after_mm = 0.0;
  std::int64_t robot_identified = 0;
  std::string die_report, die_pose_json;
  double die_rms_mm = 0.0;
  std::int64_t die_points = 0;
  std::string label;  // what the task's exports name as their calibration
};

// An input file of a task: its role (scenario, urdf, mesh, die), absolute path and sha256.
struct InputFileRow {
  std::string role, file, sha256;
};

struct TaskRow {
  std::int64_t id = 0;
  // status: running, complete or failed; `interrupted` when it is running but the process that
  // ran it is gone (killed).
  std::string scenario_name, scenario_file, status, started_utc, finished_utc, run_dir;
  std::int64_t robot_id = 0, die_id = 0, tool_id = 0;  // 0: none
  std::string error;                                   // a failed task: why (empty otherwise)
};

// How many rows of each table belong to a task.
struct TaskDetail {
  TaskRow task;
  std::vector<std::pair<std::string, std::int64_t>> row_counts;
};

class Database {
 public:
  // Opens (creating when `create` and the file is missing) and migrates to the current schema.
  // Throws InputError naming the file for a file that is not an SQLite database, one of a newer
  // schema than this program knows (left untouched), or a path that cannot be written.
  explicit Database(const std::string& path, bool create = true);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // A transaction: committed by commit(), rolled back by the destructor otherwise.
  class Transaction {
   public:
    explicit Transaction(Database& db);
    ~Transaction();
    void commit();
    Transaction(const Transaction&) = delete;
    Transaction& operator=(const Transaction&) = delete;

   private:
    Database& db_;
    bool open_ = true;
  };

  int schemaVersion() const;
  const std::string& path() const { return path_; }

  // --- Stores (call inside a Transaction) ---
  std::int64_t createTask(const Scenario& scenario, const std::string& started_utc);
  void finishTask(std::int64_t task, const std::string& status, const std::string& finished_utc,
                  const std::string& run_dir, const std::string& error = "");
  std::int64_t storeRobot(std::int64_t task, const RobotModel& robot);
  std::int64_t storeTool(std::int64_t task, const Tool& tool);
  std::int64_t storeDie(std::int64_t task, const DieEntry& die);
  // The imported die's faces (die_face) and each face's mesh (die_mesh), metres, die frame.
  void storeDieGeometry(std::int64_t die_id, const DieModel& die);
  // The faces and the whole mesh back (face order kept); the exact surfaces are not stored.
  DieModel loadDieGeometry(std::int64_t die_id);
  void storeCell(std::int64_t task, const Scenario& scenario);  // parts, polyhedra, layout
  // Tool paths in order, after those the task already has; their order is also stored as the
  // tooling sequence.
  std::vector<std::int64_t> storeToolPaths(std::int64_t task, const std::vector<ToolPath>& paths);
  // The good path: a good_path row per run (source_path[r]: the index of the planned path, in
  // the task's tooling sequence, that run r was cut from), and each knot of the trajectory as a
  // good_path_point of the run it belongs to (knot.path; the moves from home with the first),
  // with its joints, TCP, tool axis (axis_C in the TCP frame), kind and speed.
  void storeGoodPath(std::int64_t task, const std::vector<ToolPath>& runs,
                     const std::vector<int>& source_path, const Trajectory& trajectory,
                     const Vec3& axis_C);
  void storeCollisionMarks(std::int64_t task, const std::vector<CollisionMarkRow>& marks);
  // A physics run: its samples, validation (passed, the failed segments) and metrics (JSON).
  std::int64_t storeRun(std::int64_t task, double substep_s, double sim_time_s, double wall_time_s,
                        const std::vector<RunSample>& samples, const RunValidation& validation,
                        const std::string& metrics_json);
  // The same with the samples already encoded (encodeSampleBlocks), as run.samples has them.
  std::int64_t storeRun(std::int64_t task, double substep_s, double sim_time_s, double wall_time_s,
                        const std::vector<SampleBlock>& blocks, const RunValidation& validation,
                        const std::string& metrics_json);

  // What the run can be replayed from: the program's version, the scenario file's text, and
  // each input file with its role (scenario, urdf, mesh, die) and sha256.
  void storeInputs(std::int64_t task, const std::string& props_version,
                   const std::string& scenario_text, const std::vector<InputFileRow>& inputs);
  // The run's metrics: name and value as JSON text (twin/pipeline/metrics.h).
  void storeMetrics(std::int64_t task,
                    const std::vector<std::pair<std::string, std::string>>& metrics);
  std::int64_t storeExport(std::int64_t task, const ExportRow& row);
  void storeCalibration(std::int64_t task, const CalibrationRow& row);
  // The robot's export settings (robot.export): INFORM's pulses per degree of each axis (empty:
  // none given). Loaded back as stored; nullopt for a task stored before schema 10.
  void storeExportSettings(std::int64_t task, const std::vector<double>& inform_pulses_per_deg);
  std::optional<std::vector<double>> loadExportSettings(std::int64_t task);

  // --- Loads ---
  std::vector<InputFileRow> loadInputs(std::int64_t task);
  std::vector<std::pair<std::string, std::string>> loadMetrics(std::int64_t task);
  std::vector<ExportRow> loadExports(std::int64_t task);
  // nullopt: the task was planned with no calibration.
  std::optional<CalibrationRow> loadCalibration(std::int64_t task);
  // The task's layout pose of `object` (robot, die) named `name` (empty: the first); nullopt
  // when it has none.
  std::optional<Iso3> loadLayoutPose(std::int64_t task, const std::string& object);
  // The die face of each good-path run, in run order (-1: none).
  std::vector<int> loadGoodPathFaces(std::int64_t task);
  // The face of each tool path, in tooling-sequence order (-1: none).
  std::vector<int> loadToolPathFaces(std::int64_t task);
  // The failed segments of the task's last physics run: "path P pass K points A-B: reason".
  std::vector<std::string> loadFailedSegments(std::int64_t task);
  std::string robotName(std::int64_t robot_id);
  std::vector<TaskRow> tasks();
  // One task's row; throws InputError for a task the database lacks.
  TaskRow taskRow(std::int64_t task);
  TaskDetail taskDetail(std::int64_t task);
  KinematicChain loadChain(std::int64_t robot_id);
  Tool loadTool(std::int64_t tool_id);  // without the body geometry (it is not stored yet)
  DieEntry loadDie(std::int64_t die_id);
  std::vector<CellPart> loadCellParts(std::int64_t task);
  std::vector<ToolPath> loadToolPaths(std::int64_t task);  // in tooling-sequence order
  // A table's rows that belong to the task, as CSV with a header. Throws InputError for a table
  // that is not one of the task's tables.
  void exportCsv(std::int64_t task, const std::string& table, std::ostream& out);

  // PRAGMA integrity_check and foreign_key_check, for tests and `props db`.
  std::string integrityCheck();
  std::int64_t foreignKeyViolations();

  struct Statement;  // a prepared statement (database.cpp)

 private:
  friend class Transaction;
  void exec(const std::string& sql);
  void setUp();  // the newer-schema check, the pragmas and the migrations
  void exportSampleBlocks(std::int64_t task, std::ostream& out);
  [[noreturn]] void fail(const std::string& what) const;

  sqlite3* db_ = nullptr;
  std::string path_;
  bool last_busy_ = false;  // the last exec failed because another process held the lock
};

}  // namespace props
