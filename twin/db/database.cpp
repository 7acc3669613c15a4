#include "twin/db/database.h"

#include "twin/db/sample_codec.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <thread>

#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>

#include "twin/core/error.h"
#include "twin/db/schema.h"

namespace props {
namespace fs = std::filesystem;

// A prepared statement, finalized on destruction; binds by position (1-based).
struct Database::Statement {
  Statement(const Database& owner, const std::string& sql) : db(owner) {
    if (sqlite3_prepare_v2(db.db_, sql.c_str(), static_cast<int>(sql.size()), &stmt, nullptr) !=
        SQLITE_OK) {
      db.fail("cannot prepare a statement");
    }
  }
  ~Statement() { sqlite3_finalize(stmt); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, double v) { return check(sqlite3_bind_double(stmt, i, v)); }
  Statement& bind(int i, std::int64_t v) { return check(sqlite3_bind_int64(stmt, i, v)); }
  Statement& bind(int i, int v) { return check(sqlite3_bind_int(stmt, i, v)); }
  Statement& bind(int i, const std::string& v) {
    return check(
        sqlite3_bind_text(stmt, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  Statement& bindBlob(int i, const void* data, std::size_t bytes) {
    return check(sqlite3_bind_blob(stmt, i, data, static_cast<int>(bytes), SQLITE_TRANSIENT));
  }
  Statement& bindNull(int i) { return check(sqlite3_bind_null(stmt, i)); }
  // Binds a pose as x, y, z, qw, qx, qy, qz at i .. i + 6.
  Statement& bindPose(int i, const Iso3& X) {
    const Quat q = canonicalQuaternion(X.linear());
    bind(i, X.translation().x()).bind(i + 1, X.translation().y()).bind(i + 2, X.translation().z());
    return bind(i + 3, q.w()).bind(i + 4, q.x()).bind(i + 5, q.y()).bind(i + 6, q.z());
  }

  // One step: true while there is a row to read.
  bool step() {
    const int rc = sqlite3_step(stmt);
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) db.fail("a statement failed");
    return false;
  }
  // Executes and resets; the next row binds every parameter again.
  void run() {
    step();
    sqlite3_reset(stmt);
  }
  void reset() {
    sqlite3_reset(stmt);
    sqlite3_clear_bindings(stmt);
  }
  double real(int c) const { return sqlite3_column_double(stmt, c); }
  std::int64_t integer(int c) const { return sqlite3_column_int64(stmt, c); }
  std::string text(int c) const {
    const unsigned char* t = sqlite3_column_text(stmt, c);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  bool isNull(int c) const { return sqlite3_column_type(stmt, c) == SQLITE_NULL; }
  template <typename T>
  std::vector<T> blobOf(int c) const {
    const auto* data = static_cast<const unsigned char*>(sqlite3_column_blob(stmt, c));
    const std::size_t bytes = static_cast<std::size_t>(sqlite3_column_bytes(stmt, c));
    std::vector<T> out(bytes / sizeof(T));
    if (data && bytes) std::memcpy(out.data(), data, out.size() * sizeof(T));
    return out;
  }

  Statement& check(int rc) {
    if (rc != SQLITE_OK) db.fail("cannot bind a value");
    return *this;
  }

  const Database& db;
  sqlite3_stmt* stmt = nullptr;
};

void Database::fail(const std::string& what) const {
  throw InputError(path_ + ": database error: " + what + ": " +
                   (db_ ? sqlite3_errmsg(db_) : "not open"));
}

void Database::exec(const std::string& sql) {
  char* message = nullptr;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message);
  if (rc != SQLITE_OK) {
    const std::string m = message ? message : "unknown error";
    sqlite3_free(message);
    last_busy_ = (rc & 0xff) == SQLITE_BUSY || (rc & 0xff) == SQLITE_LOCKED;
    throw InputError(path_ + ": database error: " + m);
  }
}

void Database::setUp() {
  const int version = schemaVersion();
  if (version > db::schemaVersion()) {
    throw InputError(path_ + ": database schema version " + std::to_string(version) +
                     " is newer than this program's (" + std::to_string(db::schemaVersion()) +
                     "); it was left untouched");
  }
  exec("PRAGMA foreign_keys = ON");
  if (version == 0) exec("PRAGMA page_size = 16384");  // a new file: larger pages, fewer splits
  exec("PRAGMA journal_mode = WAL");
  exec("PRAGMA synchronous = NORMAL");
  exec("PRAGMA cache_size = -65536");  // 64 MiB: a million tool-path points stay in memory
  // Each step under the write lock, the version read again inside it: another process that
  // opened the same new file at the same time may have migrated it meanwhile.
  for (;;) {
    Transaction t(*this);
    const int v = schemaVersion();
    if (v >= db::schemaVersion()) break;
    exec(db::migrations()[v]);
    exec("PRAGMA user_version = " + std::to_string(v + 1));
    t.commit();
  }
}

Database::Database(const std::string& path, bool create) : path_(path) {
  std::error_code ec;
  const bool exists = fs::exists(path, ec);
  if (!exists && !create) throw InputError(path + ": no such database");
  if (exists) {
    // Read the header before SQLite touches anything: a file that is not a database is left
    // exactly as it is.
    // What was read decides, not a size taken apart from the read: another process may be
    // creating the file right now (empty, then its first page, header and all, in one write).
    std::ifstream in(path, std::ios::binary);
    char header[16] = {};
    in.read(header, 16);
    const auto got = in.gcount();
    if (got > 0 && (got < 16 || std::memcmp(header, "SQLite format 3", 16) != 0)) {
      throw InputError(path + ": not an SQLite database (expected the header 'SQLite format 3')");
    }
  } else {
    const fs::path parent = fs::path(path).parent_path();
    if (!parent.empty() && !fs::is_directory(parent, ec)) {
      throw InputError(path + ": cannot create the database: folder " + parent.string() +
                       " does not exist");
    }
  }
  const int flags = SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0);
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string m = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError(path + ": cannot open the database: " + m);
  }
  sqlite3_busy_timeout(db_, 30000);  // other processes' stages: wait, do not fail
  if (sqlite3_db_readonly(db_, "main") == 1) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError(path + ": the database is read-only (no permission to write it)");
  }
  try {
    // Several processes opening one new file at once: while one switches it to WAL, SQLite
    // answers the others "locked" at once, without waiting; they try again.
    for (int attempt = 0;; ++attempt) {
      try {
        last_busy_ = false;
        setUp();
        break;
      } catch (const InputError&) {
        if (!last_busy_ || attempt >= 500) throw;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

Database::~Database() {
  sqlite3_close(db_);
}

Database::Transaction::Transaction(Database& db) : db_(db) {
  db_.exec("BEGIN IMMEDIATE");
}
Database::Transaction::~Transaction() {
  if (open_) sqlite3_exec(db_.db_, "ROLLBACK", nullptr, nullptr, nullptr);
}
void Database::Transaction::commit() {
  db_.exec("COMMIT");
  open_ = false;
}

int Database::schemaVersion() const {
  Statement s(*this, "PRAGMA user_version");
  return s.step() ? static_cast<int>(s.integer(0)) : 0;
}

std::int64_t Database::createTask(const Scenario& scenario, const std::string& started_utc) {
  Statement s(*this,
              "INSERT INTO task (scenario_name, scenario_file, status, started_utc, pid) "
              "VALUES (?1, ?2, 'running', ?3, ?4)");
  s.bind(1, scenario.name).bind(2, scenario.file).bind(3, started_utc);
  s.bind(4, static_cast<std::int64_t>(::getpid())).run();
  return sqlite3_last_insert_rowid(db_);
}

void Database::storeInputs(std::int64_t task, const std::string& props_version,
                           const std::string& scenario_text,
                           const std::vector<InputFileRow>& inputs) {
  Statement t(*this, "UPDATE task SET props_version = ?2, scenario_text = ?3 WHERE id = ?1");
  t.bind(1, task).bind(2, props_version).bind(3, scenario_text).run();
  Statement s(*this,
              "INSERT OR REPLACE INTO task_input (task_id, role, file, sha256) "
              "VALUES (?1, ?2, ?3, ?4)");
  for (const InputFileRow& r : inputs) {
    s.bind(1, task).bind(2, r.role).bind(3, r.file).bind(4, r.sha256).run();
    s.reset();
  }
}

void Database::storeMetrics(std::int64_t task,
                            const std::vector<std::pair<std::string, std::string>>& metrics) {
  Statement s(*this,
              "INSERT OR REPLACE INTO task_metric (task_id, name, value) VALUES (?1, ?2, ?3)");
  for (const auto& [name, value] : metrics) {
    s.bind(1, task).bind(2, name).bind(3, value).run();
    s.reset();
  }
}

namespace {

Iso3 poseFrom(const Database::Statement& s, int c) {
  Iso3 X = Iso3::Identity();
  X.translation() = Vec3(s.real(c), s.real(c + 1), s.real(c + 2));
  X.linear() = Quat(s.real(c + 3), s.real(c + 4), s.real(c + 5), s.real(c + 6))
                   .normalized()
                   .toRotationMatrix();
  return X;
}

}  // namespace

std::int64_t Database::storeExport(std::int64_t task, const ExportRow& r) {
  Statement s(*this,
              "INSERT INTO export (task_id, language, file, created_utc, out_dir, files, sha256, "
              "validated, forced, calibration, points, parts, max_pos_err_m, max_rot_err_rad, "
              "max_joint_err_rad, config_mismatches, trajectory_sha256) VALUES (?1, ?2, ?3, ?4, "
              "?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17)");
  s.bind(1, task).bind(2, r.language).bind(3, r.main_file).bind(4, r.created_utc);
  s.bind(5, r.out_dir).bind(6, r.files_json).bind(7, r.sha256).bind(8, r.validated ? 1 : 0);
  s.bind(9, r.forced ? 1 : 0).bind(10, r.calibration).bind(11, r.points).bind(12, r.parts);
  s.bind(13, r.max_pos_err_m).bind(14, r.max_rot_err_rad).bind(15, r.max_joint_err_rad);
  s.bind(16, r.config_mismatches).bind(17, r.trajectory_sha256).run();
  return sqlite3_last_insert_rowid(db_);
}

void Database::storeCalibration(std::int64_t task, const CalibrationRow& r) {
  Statement s(*this,
              "INSERT INTO calibration (task_id, robot_report, robot_urdf, robot_urdf_sha256, "
              "robot_rms_after_mm, robot_identified, die_report, die_pose, die_rms_mm, "
              "die_points, label) VALUES (?1, NULLIF(?2, ''), NULLIF(?3, ''), NULLIF(?4, ''), "
              "CASE WHEN ?2 = '' THEN NULL ELSE ?5 END, CASE WHEN ?2 = '' THEN NULL ELSE ?6 END, "
              "NULLIF(?7, ''), NULLIF(?8, ''), CASE WHEN ?7 = '' THEN NULL ELSE ?9 END, "
              "CASE WHEN ?7 = '' THEN NULL ELSE ?10 END, ?11)");
  s.bind(1, task).bind(2, r.robot_report).bind(3, r.robot_urdf).bind(4, r.robot_urdf_sha256);
  s.bind(5, r.robot_rms_after_mm).bind(6, r.robot_identified).bind(7, r.die_report);
  s.bind(8, r.die_pose_json).bind(9, r.die_rms_mm).bind(10, r.die_points).bind(11, r.label).run();
}

void Database::storeExportSettings(std::int64_t task,
                                   const std::vector<double>& inform_pulses_per_deg) {
  std::string text;
  char number[32];
  for (std::size_t i = 0; i < inform_pulses_per_deg.size(); ++i) {
    std::snprintf(number, sizeof(number), "%.17g", inform_pulses_per_deg[i]);
    text += (i ? "," : "") + std::string(number);
  }
  Statement s(*this, "UPDATE task SET inform_pulses_per_deg = ?2 WHERE id = ?1");
  s.bind(1, task).bind(2, text).run();
}

std::optional<std::vector<double>> Database::loadExportSettings(std::int64_t task) {
  Statement s(*this,
              "SELECT inform_pulses_per_deg IS NULL, COALESCE(inform_pulses_per_deg, '') "
              "FROM task WHERE id = ?1");
  s.bind(1, task);
  if (!s.step()) throw InputError(path_ + ": no task " + std::to_string(task));
  if (s.integer(0)) return std::nullopt;
  std::vector<double> ppd;
  const std::string text = s.text(1);
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t j = std::min(text.find(',', i), text.size());
    char* end = nullptr;
    const std::string item = text.substr(i, j - i);
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(v) || v <= 0) {
      throw InputError(path_ + ": task " + std::to_string(task) +
                       ": inform_pulses_per_deg is not a list of positive numbers: '" + text + "'");
    }
    ppd.push_back(v);
    i = j + 1;
  }
  return ppd;
}

std::optional<CalibrationRow> Database::loadCalibration(std::int64_t task) {
  Statement s(*this,
              "SELECT COALESCE(robot_report, ''), COALESCE(robot_urdf, ''), "
              "COALESCE(robot_urdf_sha256, ''), COALESCE(robot_rms_after_mm, 0), "
              "COALESCE(robot_identified, 0), COALESCE(die_report, ''), COALESCE(die_pose, ''), "
              "COALESCE(die_rms_mm, 0), COALESCE(die_points, 0), label FROM calibration "
              "WHERE task_id = ?1");
  s.bind(1, task);
  if (!s.step()) return std::nullopt;
  CalibrationRow r;
  r.robot_report = s.text(0), r.robot_urdf = s.text(1), r.robot_urdf_sha256 = s.text(2);
  r.robot_rms_after_mm = s.real(3), r.robot_identified = s.integer(4);
  r.die_report = s.text(5), r.die_pose_json = s.text(6), r.die_rms_mm = s.real(7);
  r.die_points = s.integer(8), r.label = s.text(9);
  return r;
}

std::vector<ExportRow> Database::loadExports(std::int64_t task) {
  Statement s(*this,
              "SELECT id, language, file, created_utc, COALESCE(out_dir, ''), COALESCE(files, ''), "
              "COALESCE(sha256, ''), COALESCE(validated, 0), COALESCE(forced, 0), "
              "COALESCE(calibration, 'none'), COALESCE(points, 0), COALESCE(parts, 0), "
              "COALESCE(max_pos_err_m, 0), COALESCE(max_rot_err_rad, 0), "
              "COALESCE(max_joint_err_rad, 0), COALESCE(config_mismatches, 0), "
              "COALESCE(trajectory_sha256, '') FROM export WHERE task_id = ?1 ORDER BY id");
  s.bind(1, task);
  std::vector<ExportRow> rows;
  while (s.step()) {
    ExportRow r;
    r.id = s.integer(0);
    r.language = s.text(1), r.main_file = s.text(2), r.created_utc = s.text(3);
    r.out_dir = s.text(4), r.files_json = s.text(5), r.sha256 = s.text(6);
    r.validated = s.integer(7) != 0, r.forced = s.integer(8) != 0, r.calibration = s.text(9);
    r.points = s.integer(10), r.parts = s.integer(11);
    r.max_pos_err_m = s.real(12), r.max_rot_err_rad = s.real(13);
    r.max_joint_err_rad = s.real(14), r.config_mismatches = s.integer(15);
    r.trajectory_sha256 = s.text(16);
    rows.push_back(std::move(r));
  }
  return rows;
}

std::vector<std::pair<std::string, std::string>> Database::loadMetrics(std::int64_t task) {
  Statement s(*this, "SELECT name, value FROM task_metric WHERE task_id = ?1 ORDER BY name");
  s.bind(1, task);
  std::vector<std::pair<std::string, std::string>> out;
  while (s.step()) out.emplace_back(s.text(0), s.text(1));
  return out;
}

std::optional<Iso3> Database::loadLayoutPose(std::int64_t task, const std::string& object) {
  Statement s(*this,
              "SELECT x_m, y_m, z_m, qw, qx, qy, qz FROM layout WHERE task_id = ?1 AND object = "
              "?2 ORDER BY id LIMIT 1");
  s.bind(1, task).bind(2, object);
  if (!s.step()) return std::nullopt;
  return poseFrom(s, 0);
}

std::vector<int> Database::loadGoodPathFaces(std::int64_t task) {
  Statement s(*this,
              "SELECT COALESCE(face_index, -1) FROM good_path WHERE task_id = ?1 ORDER BY "
              "COALESCE(seq, id)");
  s.bind(1, task);
  std::vector<int> faces;
  while (s.step()) faces.push_back(static_cast<int>(s.integer(0)));
  return faces;
}

std::vector<int> Database::loadToolPathFaces(std::int64_t task) {
  Statement s(*this,
              "SELECT COALESCE(face_index, -1) FROM tool_path WHERE task_id = ?1 ORDER BY seq");
  s.bind(1, task);
  std::vector<int> faces;
  while (s.step()) faces.push_back(static_cast<int>(s.integer(0)));
  return faces;
}

std::vector<std::string> Database::loadFailedSegments(std::int64_t task) {
  Statement s(*this,
              "SELECT path, pass, first_point, last_point, reason FROM run_failed_segment WHERE "
              "run_id = (SELECT MAX(id) FROM run WHERE task_id = ?1) ORDER BY seq");
  s.bind(1, task);
  std::vector<std::string> out;
  while (s.step()) {
    out.push_back("path " + std::to_string(s.integer(0)) + " pass " + std::to_string(s.integer(1)) +
                  " points " + std::to_string(s.integer(2)) + "-" + std::to_string(s.integer(3)) +
                  ": " + s.text(4));
  }
  return out;
}

std::string Database::robotName(std::int64_t robot_id) {
  Statement s(*this, "SELECT name FROM robot WHERE id = ?1");
  s.bind(1, robot_id);
  return s.step() ? s.text(0) : "";
}

std::vector<InputFileRow> Database::loadInputs(std::int64_t task) {
  Statement s(*this, "SELECT role, file, sha256 FROM task_input WHERE task_id = ?1 ORDER BY file");
  s.bind(1, task);
  std::vector<InputFileRow> rows;
  while (s.step()) rows.push_back({s.text(0), s.text(1), s.text(2)});
  return rows;
}

void Database::finishTask(std::int64_t task, const std::string& status,
                          const std::string& finished_utc, const std::string& run_dir,
                          const std::string& error) {
  Statement s(*this,
              "UPDATE task SET status = ?2, finished_utc = ?3, run_dir = ?4, error = "
              "NULLIF(?5, '') WHERE id = ?1");
  s.bind(1, task).bind(2, status).bind(3, finished_utc).bind(4, run_dir).bind(5, error).run();
}

std::int64_t Database::storeRobot(std::int64_t task, const RobotModel& robot) {
  const KinematicChain& c = robot.chain;
  Statement r(*this,
              "INSERT INTO robot (name, urdf_file, base_link, tip_link, dof, tip_x_m, tip_y_m, "
              "tip_z_m, tip_qw, tip_qx, tip_qy, tip_qz) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, "
              "?9, ?10, ?11, ?12)");
  r.bind(1, robot.name).bind(2, robot.source_file).bind(3, c.base_link).bind(4, c.tip_link);
  r.bind(5, c.dof()).bindPose(6, c.X_BT0).run();
  const std::int64_t id = sqlite3_last_insert_rowid(db_);
  Statement j(*this,
              "INSERT INTO robot_joint (robot_id, k, name, type, ux, uy, uz, bx_m, by_m, bz_m, "
              "bounded, lower_limit, upper_limit, velocity_limit, effort_limit) VALUES (?1, ?2, "
              "?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15)");
  for (int k = 0; k < c.dof(); ++k) {
    const ZrpJoint& z = c.joints[k];
    j.bind(1, id).bind(2, k + 1).bind(3, z.name).bind(4, std::string(toString(z.type)));
    j.bind(5, z.u_B.x()).bind(6, z.u_B.y()).bind(7, z.u_B.z());
    j.bind(8, z.b_B.x()).bind(9, z.b_B.y()).bind(10, z.b_B.z()).bind(11, z.limits.bounded ? 1 : 0);
    if (z.limits.bounded) {
      j.bind(12, z.limits.lower).bind(13, z.limits.upper);
    } else {
      j.bindNull(12).bindNull(13);
    }
    j.bind(14, z.limits.velocity).bind(15, z.limits.effort).run();
  }
  Statement t(*this, "UPDATE task SET robot_id = ?2 WHERE id = ?1");
  t.bind(1, task).bind(2, id).run();
  return id;
}

std::int64_t Database::storeTool(std::int64_t task, const Tool& tool) {
  const Compliance& k = tool.compliance;
  Statement s(*this,
              "INSERT INTO tool (name, mount_x_m, mount_y_m, mount_z_m, mount_qw, mount_qx, "
              "mount_qy, mount_qz, tcp_x_m, tcp_y_m, tcp_z_m, tcp_qw, tcp_qx, tcp_qy, tcp_qz, "
              "axis_x, axis_y, axis_z, stroke_m, stiffness_n_per_m, preload_n, damping_n_s_per_m) "
              "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, "
              "?18, ?19, ?20, ?21, ?22)");
  s.bind(1, tool.name).bindPose(2, tool.X_FT).bindPose(9, tool.X_TC);
  s.bind(16, k.axis_T.x()).bind(17, k.axis_T.y()).bind(18, k.axis_T.z()).bind(19, k.stroke_m);
  s.bind(20, k.stiffness_n_per_m).bind(21, k.preload_n).bind(22, k.damping_n_s_per_m).run();
  const std::int64_t id = sqlite3_last_insert_rowid(db_);
  Statement tip(*this, "INSERT INTO tool_tip (tool_id, shape, radius_m) VALUES (?1, ?2, ?3)");
  tip.bind(1, id).bind(2, std::string(toString(tool.tip_shape))).bind(3, tool.tip_radius_m).run();
  Statement t(*this, "UPDATE task SET tool_id = ?2 WHERE id = ?1");
  t.bind(1, task).bind(2, id).run();
  return id;
}

std::int64_t Database::storeDie(std::int64_t task, const DieEntry& die) {
  Statement s(*this, "INSERT INTO die (name, cad_file, unit, scale) VALUES (?1, ?2, ?3, ?4)");
  s.bind(1, die.name).bind(2, die.cad_file).bind(3, std::string(toString(die.unit)));
  s.bind(4, die.scale).run();
  const std::int64_t id = sqlite3_last_insert_rowid(db_);
  Statement t(*this, "UPDATE task SET die_id = ?2 WHERE id = ?1");
  t.bind(1, task).bind(2, id).run();
  return id;
}

void Database::storeDieGeometry(std::int64_t die_id, const DieModel& die) {
  Statement face(*this,
                 "INSERT INTO die_face (die_id, face_index, surface_type, u_degree, v_degree, "
                 "trimmed, area_m2) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
  Statement mesh(*this,
                 "INSERT INTO die_mesh (die_id, face_index, chordal_tolerance_m, max_deviation_m, "
                 "vertices_m, triangles) VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  std::vector<double> vertices;
  std::vector<std::int32_t> triangles;
  for (const DieFace& f : die.faces) {
    face.bind(1, die_id).bind(2, f.index).bind(3, f.surface_type);
    if (f.u_degree >= 0) {
      face.bind(4, f.u_degree).bind(5, f.v_degree);
    } else {
      face.bindNull(4).bindNull(5);
    }
    face.bind(6, f.trimmed ? 1 : 0).bind(7, f.area_m2).run();
    // Each face's triangles with its own vertices, renumbered from 0.
    std::map<int, std::int32_t> local;
    vertices.clear();
    triangles.clear();
    for (int t = f.first_triangle; t < f.first_triangle + f.triangle_count; ++t) {
      for (int k = 0; k < 3; ++k) {
        const int v = die.mesh.triangles[static_cast<std::size_t>(t)][k];
        auto [it, fresh] = local.emplace(v, static_cast<std::int32_t>(local.size()));
        if (fresh) {
          const Vec3& p = die.mesh.vertices[static_cast<std::size_t>(v)];
          vertices.insert(vertices.end(), {p.x(), p.y(), p.z()});
        }
        triangles.push_back(it->second);
      }
    }
    mesh.bind(1, die_id).bind(2, f.index).bind(3, die.chordal_tol_m > 0 ? die.chordal_tol_m : 1e-9);
    mesh.bind(4, f.mesh_max_dev_m);
    mesh.bindBlob(5, vertices.data(), vertices.size() * sizeof(double));
    mesh.bindBlob(6, triangles.data(), triangles.size() * sizeof(std::int32_t)).run();
  }
}

DieModel Database::loadDieGeometry(std::int64_t die_id) {
  DieModel die;
  const DieEntry entry = loadDie(die_id);
  die.file = entry.cad_file;
  Statement face(*this,
                 "SELECT face_index, surface_type, u_degree, v_degree, trimmed, area_m2 FROM "
                 "die_face WHERE die_id = ?1 ORDER BY face_index");
  face.bind(1, die_id);
  while (face.step()) {
    DieFace f;
    f.index = static_cast<int>(face.integer(0));
    f.surface_type = face.text(1);
    f.u_degree = face.isNull(2) ? -1 : static_cast<int>(face.integer(2));
    f.v_degree = face.isNull(3) ? -1 : static_cast<int>(face.integer(3));
    f.trimmed = face.integer(4) != 0;
    f.area_m2 = face.real(5);
    die.area_m2 += f.area_m2;
    die.faces.push_back(f);
  }
  Statement mesh(*this,
                 "SELECT face_index, chordal_tolerance_m, max_deviation_m, vertices_m, triangles "
                 "FROM die_mesh WHERE die_id = ?1 ORDER BY face_index");
  mesh.bind(1, die_id);
  while (mesh.step()) {
    const int index = static_cast<int>(mesh.integer(0));
    const auto it = std::find_if(die.faces.begin(), die.faces.end(),
                                 [&](const DieFace& f) { return f.index == index; });
    if (it == die.faces.end()) throw InputError(path_ + ": die_mesh of a face not in die_face");
    die.chordal_tol_m = mesh.real(1);
    it->mesh_max_dev_m = mesh.real(2);
    die.mesh_max_dev_m = std::max(die.mesh_max_dev_m, it->mesh_max_dev_m);
    const std::vector<double> v = mesh.blobOf<double>(3);
    const std::vector<std::int32_t> t = mesh.blobOf<std::int32_t>(4);
    if (v.size() % 3 || t.size() % 3) throw InputError(path_ + ": die_mesh blob of a wrong size");
    const int base = static_cast<int>(die.mesh.vertices.size());
    for (std::size_t k = 0; k < v.size(); k += 3) {
      die.mesh.vertices.emplace_back(v[k], v[k + 1], v[k + 2]);
      die.bounds.extend(die.mesh.vertices.back());
    }
    it->first_triangle = static_cast<int>(die.mesh.triangles.size());
    it->triangle_count = static_cast<int>(t.size() / 3);
    for (std::size_t k = 0; k < t.size(); k += 3) {
      die.mesh.triangles.emplace_back(base + t[k], base + t[k + 1], base + t[k + 2]);
    }
  }
  return die;
}

void Database::storeCell(std::int64_t task, const Scenario& scenario) {
  Statement layout(*this,
                   "INSERT INTO layout (task_id, object, name, x_m, y_m, z_m, qw, qx, qy, qz) "
                   "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)");
  layout.bind(1, task).bind(2, std::string("robot")).bind(3, scenario.cell.robot.urdf_file);
  layout.bindPose(4, scenario.cell.robot.X_WB).run();
  if (!scenario.cell.die.cad_file.empty()) {
    layout.bind(1, task).bind(2, std::string("die")).bind(3, scenario.cell.die.name);
    layout.bindPose(4, scenario.cell.die.X_WD).run();
  }
  Statement part(*this, "INSERT INTO cell_part (task_id, name, kind) VALUES (?1, ?2, ?3)");
  Statement poly(*this,
                 "INSERT INTO part_polyhedron (part_id, piece, plane_count, planes, vertices_m) "
                 "VALUES (?1, ?2, ?3, ?4, ?5)");
  std::vector<double> planes, vertices;
  for (const CellPart& p : scenario.cell.parts) {
    const std::string kind = toString(p.kind);
    part.bind(1, task).bind(2, p.name).bind(3, kind).run();
    const std::int64_t part_id = sqlite3_last_insert_rowid(db_);
    layout.bind(1, task).bind(2, kind).bind(3, p.name).bindPose(4, p.X_WP).run();
    for (std::size_t i = 0; i < p.shape_P.pieces.size(); ++i) {
      const ConvexPolyhedron& c = p.shape_P.pieces[i];
      planes.clear();
      vertices.clear();
      for (const Plane& pl : c.planes())
        planes.insert(planes.end(), {pl.n.x(), pl.n.y(), pl.n.z(), pl.d});
      for (const Vec3& v : c.vertices()) vertices.insert(vertices.end(), {v.x(), v.y(), v.z()});
      poly.bind(1, part_id)
          .bind(2, static_cast<int>(i))
          .bind(3, static_cast<int>(c.planes().size()));
      poly.bindBlob(4, planes.data(), planes.size() * sizeof(double));
      poly.bindBlob(5, vertices.data(), vertices.size() * sizeof(double)).run();
    }
  }
}

std::vector<std::int64_t> Database::storeToolPaths(std::int64_t task,
                                                   const std::vector<ToolPath>& paths) {
  Statement head(
      *this,
      "INSERT INTO tool_path (task_id, seq, face_index, pattern, frame) VALUES (?1, ?2, ?3, ?4, "
      "?5)");
  Statement point(*this,
                  "INSERT INTO tool_path_point (tool_path_id, i, x_m, y_m, z_m, axis_x, axis_y, "
                  "axis_z, feed_m_per_s, kind, pass) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, "
                  "?10, ?11)");
  Statement order(
      *this, "INSERT INTO tooling_sequence (task_id, position, tool_path_id) VALUES (?1, ?2, ?3)");
  // Appends after the task's paths already stored.
  Statement next(*this, "SELECT COALESCE(MAX(seq) + 1, 0) FROM tool_path WHERE task_id = ?1");
  next.bind(1, task);
  next.step();
  const std::int64_t first = next.integer(0);
  std::vector<std::int64_t> ids;
  for (std::size_t s = 0; s < paths.size(); ++s) {
    const ToolPath& path = paths[s];
    const std::int64_t seq = first + static_cast<std::int64_t>(s);
    head.bind(1, task).bind(2, seq);
    if (path.face_index >= 0) {
      head.bind(3, path.face_index);
    } else {
      head.bindNull(3);
    }
    head.bind(4, path.pattern).bind(5, std::string(toString(path.frame))).run();
    const std::int64_t id = sqlite3_last_insert_rowid(db_);
    ids.push_back(id);
    for (std::size_t i = 0; i < path.points.size(); ++i) {
      const ToolPathPoint& p = path.points[i];
      point.bind(1, id).bind(2, static_cast<std::int64_t>(i));
      point.bind(3, p.p_P.x()).bind(4, p.p_P.y()).bind(5, p.p_P.z());
      point.bind(6, p.axis_P.x()).bind(7, p.axis_P.y()).bind(8, p.axis_P.z());
      point.bind(9, p.feed_m_per_s).bind(10, static_cast<int>(p.kind)).bind(11, p.pass).run();
    }
    order.bind(1, task).bind(2, seq).bind(3, id).run();
  }
  return ids;
}

void Database::storeGoodPath(std::int64_t task, const std::vector<ToolPath>& runs,
                             const std::vector<int>& source_path, const Trajectory& trajectory,
                             const Vec3& axis_C) {
  Statement head(*this,
                 "INSERT INTO good_path (task_id, tool_path_id, exportable, seq, face_index) "
                 "VALUES (?1, (SELECT tool_path_id FROM tooling_sequence WHERE task_id = ?1 AND "
                 "position = ?2), 0, ?3, ?4)");
  Statement point(*this,
                  "INSERT INTO good_path_point (good_path_id, i, x_m, y_m, z_m, axis_x, axis_y, "
                  "axis_z, feed_m_per_s, kind, joints_rad, t_s) VALUES (?1, ?2, ?3, ?4, ?5, ?6, "
                  "?7, ?8, ?9, ?10, ?11, ?12)");
  std::vector<std::int64_t> ids;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    head.bind(1, task).bind(2, static_cast<std::int64_t>(source_path.at(r)));
    head.bind(3, static_cast<std::int64_t>(r));
    if (runs[r].face_index >= 0) {
      head.bind(4, runs[r].face_index);
    } else {
      head.bindNull(4);
    }
    head.run();
    ids.push_back(sqlite3_last_insert_rowid(db_));
  }
  if (ids.empty()) return;
  std::vector<std::int64_t> next(ids.size(), 0);
  const auto& knots = trajectory.knots;
  for (std::size_t k = 0; k < knots.size(); ++k) {
    const TrajectoryKnot& kn = knots[k];
    const std::size_t r = kn.path >= 0 && std::size_t(kn.path) < ids.size() ? kn.path : 0;
    const Vec3 p = kn.X_WC.translation();
    const Vec3 a = kn.X_WC.linear() * axis_C;
    const double dt = k == 0 ? 0.0 : kn.t_s - knots[k - 1].t_s;
    const double speed =
        k == 0 || !(dt > 0.0) ? 0.0 : (p - knots[k - 1].X_WC.translation()).norm() / dt;
    point.bind(1, ids[r]).bind(2, next[r]++);
    point.bind(3, p.x()).bind(4, p.y()).bind(5, p.z());
    point.bind(6, a.x()).bind(7, a.y()).bind(8, a.z());
    point.bind(9, speed).bind(10, static_cast<int>(kn.kind));
    point.bindBlob(11, kn.q.data(), kn.q.size() * sizeof(double)).bind(12, kn.t_s).run();
  }
}

void Database::storeCollisionMarks(std::int64_t task, const std::vector<CollisionMarkRow>& marks) {
  Statement row(*this,
                "INSERT INTO collision_mark (task_id, face_index, pass, idx, x_m, y_m, z_m, mark, "
                "reason, tilt_rad) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)");
  for (const CollisionMarkRow& m : marks) {
    row.bind(1, task);
    if (m.face >= 0) {
      row.bind(2, m.face);
    } else {
      row.bindNull(2);
    }
    row.bind(3, m.pass).bind(4, m.idx);
    row.bind(5, m.p_W.x()).bind(6, m.p_W.y()).bind(7, m.p_W.z()).bind(8, m.mark);
    row.bind(9, m.reason).bind(10, m.tilt_rad).run();
  }
}

std::int64_t Database::storeRun(std::int64_t task, double substep_s, double sim_time_s,
                                double wall_time_s, const std::vector<RunSample>& samples,
                                const RunValidation& v, const std::string& metrics_json) {
  return storeRun(task, substep_s, sim_time_s, wall_time_s, encodeSampleBlocks(samples, substep_s),
                  v, metrics_json);
}

std::int64_t Database::storeRun(std::int64_t task, double substep_s, double sim_time_s,
                                double wall_time_s, const std::vector<SampleBlock>& blocks,
                                const RunValidation& v, const std::string& metrics_json) {
  Statement run(*this,
                "INSERT INTO run (task_id, substep_s, force_target_n, force_tolerance_n, passed, "
                "metrics_json, sim_time_s, wall_time_s) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  run.bind(1, task).bind(2, substep_s).bind(3, v.band.target_n).bind(4, v.band.tolerance_n);
  run.bind(5, v.validated ? 1 : 0).bind(6, metrics_json).bind(7, sim_time_s).bind(8, wall_time_s);
  run.run();
  const std::int64_t id = sqlite3_last_insert_rowid(db_);
  // The samples, a block a pass, compact (sample_codec.h).
  Statement block(*this,
                  "INSERT INTO run_sample_block (run_id, seq, first_i, samples, path, pass, data) "
                  "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const SampleBlock& b = blocks[k];
    block.bind(1, id).bind(2, static_cast<std::int64_t>(k));
    block.bind(3, static_cast<std::int64_t>(b.first)).bind(4, static_cast<std::int64_t>(b.count));
    block.bind(5, b.path).bind(6, b.pass).bindBlob(7, b.data.data(), b.data.size()).run();
  }
  Statement seg(*this,
                "INSERT INTO run_failed_segment (run_id, seq, path, pass, first_point, "
                "last_point, t_begin_s, t_end_s, samples, reason, worst_force_n) VALUES (?1, ?2, "
                "?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)");
  for (std::size_t k = 0; k < v.failed.size(); ++k) {
    const FailedSegment& f = v.failed[k];
    seg.bind(1, id).bind(2, static_cast<std::int64_t>(k)).bind(3, f.path).bind(4, f.pass);
    seg.bind(5, f.first_point).bind(6, f.last_point).bind(7, f.t_begin_s).bind(8, f.t_end_s);
    seg.bind(9, f.samples).bind(10, f.reason).bind(11, f.worst_force_n).run();
  }
  return id;
}

std::vector<ToolPath> Database::loadToolPaths(std::int64_t task) {
  Statement head(*this,
                 "SELECT tp.id, tp.face_index, tp.pattern, tp.frame FROM tooling_sequence ts JOIN "
                 "tool_path tp ON tp.id = ts.tool_path_id WHERE ts.task_id = ?1 ORDER BY "
                 "ts.position");
  Statement point(*this,
                  "SELECT x_m, y_m, z_m, axis_x, axis_y, axis_z, feed_m_per_s, kind, pass FROM "
                  "tool_path_point WHERE tool_path_id = ?1 ORDER BY i");
  std::vector<ToolPath> out;
  head.bind(1, task);
  while (head.step()) {
    ToolPath path;
    path.face_index =
        sqlite3_column_type(head.stmt, 1) == SQLITE_NULL ? -1 : static_cast<int>(head.integer(1));
    path.pattern = head.text(2);
    if (!enumFrom(head.text(3), path.frame)) {
      throw InputError(path_ + ": tool_path " + std::to_string(head.integer(0)) + ": frame '" +
                       head.text(3) + "': expected die or world");
    }
    point.bind(1, head.integer(0));
    while (point.step()) {
      ToolPathPoint p;
      p.p_P = Vec3(point.real(0), point.real(1), point.real(2));
      p.axis_P = Vec3(point.real(3), point.real(4), point.real(5));
      p.feed_m_per_s = point.real(6);
      p.kind = static_cast<MoveKind>(point.integer(7));
      p.pass = static_cast<int>(point.integer(8));
      path.points.push_back(p);
    }
    point.reset();
    out.push_back(std::move(path));
  }
  return out;
}

KinematicChain Database::loadChain(std::int64_t robot_id) {
  Statement r(*this,
              "SELECT base_link, tip_link, tip_x_m, tip_y_m, tip_z_m, tip_qw, tip_qx, tip_qy, "
              "tip_qz FROM robot WHERE id = ?1");
  r.bind(1, robot_id);
  if (!r.step()) throw InputError(path_ + ": no robot " + std::to_string(robot_id));
  KinematicChain c;
  c.base_link = r.text(0);
  c.tip_link = r.text(1);
  c.X_BT0 = poseFrom(r, 2);
  Statement j(*this,
              "SELECT name, type, ux, uy, uz, bx_m, by_m, bz_m, bounded, lower_limit, "
              "upper_limit, velocity_limit, effort_limit FROM robot_joint WHERE robot_id = ?1 "
              "ORDER BY k");
  j.bind(1, robot_id);
  while (j.step()) {
    ZrpJoint z;
    z.name = j.text(0);
    z.type = j.text(1) == "prismatic" ? JointType::kPrismatic : JointType::kRevolute;
    z.u_B = Vec3(j.real(2), j.real(3), j.real(4));
    z.b_B = Vec3(j.real(5), j.real(6), j.real(7));
    z.limits.bounded = j.integer(8) != 0;
    if (z.limits.bounded) {
      z.limits.lower = j.real(9);
      z.limits.upper = j.real(10);
    }
    z.limits.velocity = j.real(11);
    z.limits.effort = j.real(12);
    c.joints.push_back(z);
  }
  return c;
}

Tool Database::loadTool(std::int64_t tool_id) {
  Statement s(
      *this,
      "SELECT name, mount_x_m, mount_y_m, mount_z_m, mount_qw, mount_qx, mount_qy, "
      "mount_qz, tcp_x_m, tcp_y_m, tcp_z_m, tcp_qw, tcp_qx, tcp_qy, tcp_qz, axis_x, axis_y, "
      "axis_z, stroke_m, stiffness_n_per_m, preload_n, damping_n_s_per_m FROM tool WHERE id = ?1");
  s.bind(1, tool_id);
  if (!s.step()) throw InputError(path_ + ": no tool " + std::to_string(tool_id));
  Tool t;
  t.name = s.text(0);
  t.X_FT = poseFrom(s, 1);
  t.X_TC = poseFrom(s, 8);
  t.compliance.axis_T = Vec3(s.real(15), s.real(16), s.real(17));
  t.compliance.stroke_m = s.real(18);
  t.compliance.stiffness_n_per_m = s.real(19);
  t.compliance.preload_n = s.real(20);
  t.compliance.damping_n_s_per_m = s.real(21);
  Statement tip(*this,
                "SELECT shape, radius_m FROM tool_tip WHERE tool_id = ?1 ORDER BY id LIMIT 1");
  tip.bind(1, tool_id);
  if (tip.step()) {
    t.tip_shape = tip.text(0) == "disc" ? TipShape::kDisc : TipShape::kSphere;
    t.tip_radius_m = tip.real(1);
  }
  return t;
}

DieEntry Database::loadDie(std::int64_t die_id) {
  Statement s(*this, "SELECT name, cad_file, unit FROM die WHERE id = ?1");
  s.bind(1, die_id);
  if (!s.step()) throw InputError(path_ + ": no die " + std::to_string(die_id));
  DieEntry d;
  d.name = s.text(0);
  d.cad_file = s.text(1);
  if (!lengthUnitFrom(s.text(2), d.unit)) {
    throw InputError(path_ + ": die " + std::to_string(die_id) + ": unknown unit '" + s.text(2) +
                     "'");
  }
  Statement pose(*this,
                 "SELECT l.x_m, l.y_m, l.z_m, l.qw, l.qx, l.qy, l.qz FROM layout l JOIN task t ON "
                 "t.id = l.task_id WHERE t.die_id = ?1 AND l.object = 'die' LIMIT 1");
  pose.bind(1, die_id);
  if (pose.step()) d.X_WD = poseFrom(pose, 0);
  return d;
}

std::vector<CellPart> Database::loadCellParts(std::int64_t task) {
  Statement part(*this,
                 "SELECT p.id, p.name, p.kind, l.x_m, l.y_m, l.z_m, l.qw, l.qx, l.qy, l.qz FROM "
                 "cell_part p JOIN layout l ON l.task_id = p.task_id AND l.name = p.name AND "
                 "l.object = p.kind WHERE p.task_id = ?1 ORDER BY p.id");
  Statement poly(
      *this, "SELECT planes, vertices_m FROM part_polyhedron WHERE part_id = ?1 ORDER BY piece");
  std::vector<CellPart> out;
  part.bind(1, task);
  while (part.step()) {
    CellPart p;
    p.name = part.text(1);
    const std::string kind = part.text(2);
    p.kind = kind == "tool_stand" ? PartKind::kToolStand
             : kind == "fixture"  ? PartKind::kFixture
                                  : PartKind::kTable;
    p.X_WP = poseFrom(part, 3);
    poly.bind(1, part.integer(0));
    while (poly.step()) {
      // Vertices and planes are stored; the faces are the hull of the vertices, so the solid is
      // rebuilt as the intersection of its stored planes around its stored vertices.
      const auto* v = static_cast<const double*>(sqlite3_column_blob(poly.stmt, 1));
      const int nv = sqlite3_column_bytes(poly.stmt, 1) / static_cast<int>(3 * sizeof(double));
      std::vector<Vec3> vertices;
      for (int i = 0; i < nv; ++i) vertices.emplace_back(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
      const auto* pl = static_cast<const double*>(sqlite3_column_blob(poly.stmt, 0));
      const int np = sqlite3_column_bytes(poly.stmt, 0) / static_cast<int>(4 * sizeof(double));
      std::vector<Plane> planes;
      for (int i = 0; i < np; ++i)
        planes.push_back({Vec3(pl[4 * i], pl[4 * i + 1], pl[4 * i + 2]), pl[4 * i + 3]});
      p.shape_P.pieces.push_back(
          ConvexPolyhedron::fromPlanesAndVertices(std::move(planes), std::move(vertices)));
    }
    poly.reset();
    out.push_back(std::move(p));
  }
  return out;
}

namespace {

constexpr const char* kTaskColumns =
    "SELECT id, scenario_name, scenario_file, status, started_utc, COALESCE(finished_utc, ''), "
    "COALESCE(run_dir, ''), COALESCE(robot_id, 0), COALESCE(die_id, 0), COALESCE(tool_id, 0), "
    "COALESCE(pid, 0), COALESCE(error, '') FROM task";

// The task row the statement stands on; a running task whose process (on this machine) is gone
// was killed before it could say so: interrupted.
TaskRow taskRowOf(const Database::Statement& s) {
  TaskRow t{s.integer(0), s.text(1),    s.text(2),    s.text(3),    s.text(4), s.text(5),
            s.text(6),    s.integer(7), s.integer(8), s.integer(9), s.text(11)};
  const auto pid = static_cast<pid_t>(s.integer(10));
  if (t.status == "running" && pid > 0 && ::kill(pid, 0) != 0 && errno == ESRCH) {
    t.status = "interrupted";
  }
  return t;
}

}  // namespace

std::vector<TaskRow> Database::tasks() {
  Statement s(*this, std::string(kTaskColumns) + " ORDER BY id");
  std::vector<TaskRow> out;
  while (s.step()) out.push_back(taskRowOf(s));
  return out;
}

TaskRow Database::taskRow(std::int64_t task) {
  Statement s(*this, std::string(kTaskColumns) + " WHERE id = ?1");
  s.bind(1, task);
  if (!s.step()) throw InputError(path_ + ": no task " + std::to_string(task));
  return taskRowOf(s);
}

TaskDetail Database::taskDetail(std::int64_t task) {
  TaskDetail d;
  d.task = taskRow(task);
  for (const auto& table : db::exportableTables()) {
    Statement s(*this,
                std::string("SELECT COUNT(*) FROM ") + table.name + " WHERE " + table.task_filter);
    s.bind(1, task);
    s.step();
    std::int64_t rows = s.integer(0);
    if (std::string(table.name) == "run_sample") {
      // The samples stored in blocks count as rows of run_sample, as export-csv gives them.
      Statement b(*this,
                  "SELECT COALESCE(SUM(samples), 0) FROM run_sample_block WHERE run_id IN "
                  "(SELECT id FROM run WHERE task_id = ?1)");
      b.bind(1, task);
      b.step();
      rows += b.integer(0);
    }
    d.row_counts.emplace_back(table.name, rows);
  }
  return d;
}

void Database::exportCsv(std::int64_t task, const std::string& table, std::ostream& out) {
  const db::ExportableTable* found = nullptr;
  std::string names;
  for (const auto& t : db::exportableTables()) {
    if (table == t.name) found = &t;
    names += (names.empty() ? "" : ", ") + std::string(t.name);
  }
  if (!found) throw InputError("table '" + table + "': expected one of " + names);
  taskDetail(task);  // throws for an unknown task
  Statement s(*this, std::string("SELECT * FROM ") + found->name + " WHERE " + found->task_filter);
  s.bind(1, task);
  const int n = sqlite3_column_count(s.stmt);
  for (int c = 0; c < n; ++c) out << (c ? "," : "") << sqlite3_column_name(s.stmt, c);
  out << "\n";
  char buf[40];
  while (s.step()) {
    for (int c = 0; c < n; ++c) {
      if (c) out << ",";
      switch (sqlite3_column_type(s.stmt, c)) {
        case SQLITE_NULL:
          break;
        case SQLITE_INTEGER:
          out << s.integer(c);
          break;
        case SQLITE_FLOAT:
          std::snprintf(buf, sizeof buf, "%.17g", s.real(c));
          out << buf;
          break;
        case SQLITE_BLOB:
          out << "<blob " << sqlite3_column_bytes(s.stmt, c) << " bytes>";
          break;
        default: {
          std::string t = s.text(c);
          if (t.find_first_of(",\"\n") != std::string::npos) {
            std::string q = "\"";
            for (char ch : t) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
            t = q + "\"";
          }
          out << t;
        }
      }
    }
    out << "\n";
  }
  if (table == "run_sample") exportSampleBlocks(task, out);
}

void Database::exportSampleBlocks(std::int64_t task, std::ostream& out) {
  // The rows of run_sample, in its columns and formats, from the blocks of runs stored compactly.
  Statement s(*this,
              "SELECT b.run_id, b.seq, b.first_i, b.data FROM run_sample_block b JOIN run r ON "
              "r.id = b.run_id WHERE r.task_id = ?1 ORDER BY b.run_id, b.seq");
  s.bind(1, task);
  std::vector<RunSample> samples;
  char buf[40];
  // As SQLite gives a REAL column back: NaN is stored as NULL, -0 as the integer 0.
  auto real = [&](double v) {
    if (std::isnan(v)) return;
    std::snprintf(buf, sizeof buf, "%.17g", v == 0.0 ? 0.0 : v);
    out << buf;
  };
  while (s.step()) {
    const std::string where = path_ + ": run_sample_block (run " + std::to_string(s.integer(0)) +
                              ", block " + std::to_string(s.integer(1)) + ")";
    const auto* data = static_cast<const char*>(sqlite3_column_blob(s.stmt, 3));
    samples.clear();
    decodeSamples(std::string_view(data, sqlite3_column_bytes(s.stmt, 3)), where, samples);
    std::int64_t i = s.integer(2);
    for (const RunSample& x : samples) {
      out << s.integer(0) << ',' << i++ << ',';
      // run_id, i, t_s, path_index, force_n, lateral_force_n, compression_m, contacts, pass,
      // kind, cmd_x_m, cmd_y_m, cmd_z_m, tcp_x_m, tcp_y_m, tcp_z_m, spring_force_n,
      // contact_x_m, contact_y_m, contact_z_m, joint_error_rad
      real(x.t_s);
      out << ',' << x.global_point << ',';
      real(x.force_n);
      out << ',';
      real(x.lateral_force_n);
      out << ',';
      real(x.compression_m);
      out << ',' << x.contacts << ',' << x.pass << ',' << static_cast<int>(x.kind);
      for (double v : {x.p_WC_cmd.x(), x.p_WC_cmd.y(), x.p_WC_cmd.z(), x.p_WC.x(), x.p_WC.y(),
                       x.p_WC.z(), x.spring_force_n}) {
        out << ',';
        real(v);
      }
      for (int k = 0; k < 3; ++k) {
        out << ',';
        if (x.contacts > 0) real(x.p_W_contact[k]);
      }
      out << ',';
      real(x.joint_error_rad);
      out << '\n';
    }
  }
}

std::string Database::integrityCheck() {
  Statement s(*this, "PRAGMA integrity_check");
  return s.step() ? s.text(0) : "";
}

std::int64_t Database::foreignKeyViolations() {
  Statement s(*this, "PRAGMA foreign_key_check");
  std::int64_t n = 0;
  while (s.step()) ++n;
  return n;
}

}  // namespace props
