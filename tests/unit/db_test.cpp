// The database (twin/db): the schema, round trips, stage transactions, a process killed in the
// middle of a stage, and bad files. Messages are pinned: they are part of the interface.

#include "twin/db/database.h"
#include "twin/db/schema.h"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <poll.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include "twin/core/error.h"
#include "twin/scenario/scenario_loader.h"
#include "twin/urdf/urdf_loader.h"

namespace props {
namespace {

namespace fs = std::filesystem;

std::string freshPath(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("props_db_" + name + ".db");
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(p.string() + suffix);
  return p.string();
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<ToolPath> randomPaths(int paths, int points, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<ToolPath> out(paths);
  for (int k = 0; k < paths; ++k) {
    out[k].face_index = k % 3 == 0 ? -1 : k;
    out[k].pattern = k % 2 ? "zigzag" : "contour";
    for (int i = 0; i < points; ++i) {
      ToolPathPoint p;
      p.p_P = Vec3(u(rng), u(rng), u(rng));
      p.axis_P = Vec3(u(rng), u(rng), u(rng)).normalized();
      p.feed_m_per_s = std::abs(u(rng)) * 0.05;
      p.kind = static_cast<MoveKind>(i % 4);
      p.pass = i / 50;
      out[k].points.push_back(p);
    }
  }
  return out;
}

Scenario defaultScenario() {
  return loadScenario(std::string(PROPS_SOURCE_DIR) + "/scenarios/default.yaml");
}

TEST(Database, SchemaHasThePapersThreeGroupsOfTables) {
  const std::string path = freshPath("schema");
  Database db(path);
  EXPECT_EQ(db.schemaVersion(), 10);
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  for (const char* table : {"die",
                            "die_face",
                            "die_mesh",
                            "robot",
                            "robot_joint",
                            "tool",
                            "tool_tip",
                            "cell_part",
                            "part_polyhedron",
                            "task",
                            "layout",
                            "tool_path",
                            "tool_path_point",
                            "tooling_sequence",
                            "good_path",
                            "good_path_point",
                            "collision_mark",
                            "run",
                            "run_sample",
                            "run_sample_block",
                            "run_failed_segment",
                            "export",
                            "calibration"}) {
    sqlite3_stmt* s = nullptr;
    sqlite3_prepare_v2(raw, "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name = ?1",
                       -1, &s, nullptr);
    sqlite3_bind_text(s, 1, table, -1, SQLITE_STATIC);
    ASSERT_EQ(sqlite3_step(s), SQLITE_ROW);
    EXPECT_EQ(sqlite3_column_int(s, 0), 1) << table;
    sqlite3_finalize(s);
  }
  sqlite3_close(raw);
}

TEST(Database, TaskRoundTripIsBitIdentical) {
  const std::string path = freshPath("roundtrip");
  const Scenario s = defaultScenario();
  const RobotModel robot = loadUrdfRobot(s.cell.robot.urdf_file);
  auto paths = randomPaths(5, 1000, 3);
  paths[1].frame = PathFrame::kWorld;  // the frame of each path is stored with it
  std::int64_t task = 0, robot_id = 0;
  {
    Database db(path);
    Database::Transaction t(db);
    task = db.createTask(s, "20261213T000000Z");
    robot_id = db.storeRobot(task, robot);
    db.storeTool(task, s.cell.tool);
    db.storeCell(task, s);
    db.storeToolPaths(task, paths);
    t.commit();
  }
  Database db(path, false);
  const auto loaded = db.loadToolPaths(task);
  ASSERT_EQ(loaded.size(), paths.size());
  for (std::size_t k = 0; k < paths.size(); ++k) {
    EXPECT_EQ(loaded[k].face_index, paths[k].face_index);
    EXPECT_EQ(loaded[k].pattern, paths[k].pattern);
    EXPECT_EQ(loaded[k].frame, paths[k].frame);
    ASSERT_EQ(loaded[k].points.size(), paths[k].points.size());
    for (std::size_t i = 0; i < paths[k].points.size(); ++i) {
      const ToolPathPoint& a = paths[k].points[i];
      const ToolPathPoint& b = loaded[k].points[i];
      // Bit for bit: a REAL column is an IEEE double.
      EXPECT_EQ(std::memcmp(a.p_P.data(), b.p_P.data(), sizeof(double) * 3), 0);
      EXPECT_EQ(std::memcmp(a.axis_P.data(), b.axis_P.data(), sizeof(double) * 3), 0);
      EXPECT_EQ(a.feed_m_per_s, b.feed_m_per_s);
      EXPECT_EQ(a.kind, b.kind);
      EXPECT_EQ(a.pass, b.pass);
    }
  }
  const KinematicChain c = db.loadChain(robot_id);
  ASSERT_EQ(c.dof(), robot.chain.dof());
  for (int k = 0; k < c.dof(); ++k) {
    EXPECT_EQ(c.joints[k].u_B, robot.chain.joints[k].u_B);
    EXPECT_EQ(c.joints[k].b_B, robot.chain.joints[k].b_B);
    EXPECT_EQ(c.joints[k].limits.lower, robot.chain.joints[k].limits.lower);
  }
  EXPECT_LT((c.X_BT0.matrix() - robot.chain.X_BT0.matrix()).norm(), 1e-15);
  const Tool tool = db.loadTool(db.taskDetail(task).task.tool_id);
  EXPECT_EQ(tool.name, s.cell.tool.name);
  EXPECT_EQ(tool.tip_radius_m, s.cell.tool.tip_radius_m);
  EXPECT_EQ(tool.compliance.stiffness_n_per_m, s.cell.tool.compliance.stiffness_n_per_m);
  EXPECT_LT((tool.X_TC.matrix() - s.cell.tool.X_TC.matrix()).norm(), 1e-15);
  const auto parts = db.loadCellParts(task);
  ASSERT_EQ(parts.size(), s.cell.parts.size());
  for (std::size_t i = 0; i < parts.size(); ++i) {
    EXPECT_EQ(parts[i].name, s.cell.parts[i].name);
    EXPECT_EQ(parts[i].kind, s.cell.parts[i].kind);
    EXPECT_LT((parts[i].X_WP.matrix() - s.cell.parts[i].X_WP.matrix()).norm(), 1e-15);
    ASSERT_EQ(parts[i].shape_P.pieces.size(), s.cell.parts[i].shape_P.pieces.size());
    for (std::size_t k = 0; k < parts[i].shape_P.pieces.size(); ++k) {
      const auto& a = parts[i].shape_P.pieces[k];
      const auto& b = s.cell.parts[i].shape_P.pieces[k];
      ASSERT_EQ(a.planes().size(), b.planes().size());
      for (std::size_t j = 0; j < a.planes().size(); ++j) {
        EXPECT_EQ(a.planes()[j].n, b.planes()[j].n);
        EXPECT_EQ(a.planes()[j].d, b.planes()[j].d);
      }
      EXPECT_EQ(a.vertices(), b.vertices());
      EXPECT_NEAR(a.volume(), b.volume(), 1e-12);
    }
  }
  const TaskDetail d = db.taskDetail(task);
  EXPECT_EQ(d.task.status, "running");
  std::ostringstream csv;
  db.exportCsv(task, "tool_path", csv);
  EXPECT_EQ(csv.str().substr(0, csv.str().find('\n')), "id,task_id,seq,face_index,pattern,frame");
  EXPECT_THROW(db.exportCsv(task, "sqlite_master", csv), InputError);
}

TEST(Database, DieFacesAndMeshesRoundTrip) {
  const std::string path = freshPath("die_geometry");
  DieModel die;
  die.chordal_tol_m = 1e-4;
  // Two faces: a square of two triangles and a triangle sharing none of its vertices.
  die.mesh.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0),
                       Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0, 1, 1)};
  die.mesh.triangles = {Eigen::Vector3i(0, 1, 2), Eigen::Vector3i(0, 2, 3),
                        Eigen::Vector3i(4, 5, 6)};
  DieFace a;
  a.index = 0;
  a.surface_type = "plane";
  a.trimmed = true;
  a.area_m2 = 1.0;
  a.first_triangle = 0;
  a.triangle_count = 2;
  DieFace b;
  b.index = 1;
  b.surface_type = "bspline";
  b.u_degree = 3;
  b.v_degree = 2;
  b.area_m2 = 0.5;
  b.first_triangle = 2;
  b.triangle_count = 1;
  b.mesh_max_dev_m = 2.5e-5;
  die.faces = {a, b};
  const Scenario s = defaultScenario();
  std::int64_t die_id = 0;
  {
    Database db(path);
    Database::Transaction t(db);
    const std::int64_t task = db.createTask(s, "20261213T000000Z");
    die_id = db.storeDie(task, s.cell.die);
    db.storeDieGeometry(die_id, die);
    t.commit();
  }
  Database db(path, false);
  const DieModel loaded = db.loadDieGeometry(die_id);
  ASSERT_EQ(loaded.faces.size(), 2u);
  EXPECT_EQ(loaded.faces[1].surface_type, "bspline");
  EXPECT_EQ(loaded.faces[1].u_degree, 3);
  EXPECT_EQ(loaded.faces[0].u_degree, -1);
  EXPECT_TRUE(loaded.faces[0].trimmed);
  EXPECT_FALSE(loaded.faces[1].trimmed);
  EXPECT_EQ(loaded.faces[1].mesh_max_dev_m, 2.5e-5);
  EXPECT_DOUBLE_EQ(loaded.area_m2, 1.5);
  ASSERT_EQ(loaded.mesh.triangles.size(), 3u);
  EXPECT_EQ(loaded.faces[1].first_triangle, 2);
  for (std::size_t t = 0; t < 3; ++t) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(loaded.mesh.vertices[static_cast<std::size_t>(loaded.mesh.triangles[t][k])],
                die.mesh.vertices[static_cast<std::size_t>(die.mesh.triangles[t][k])]);
    }
  }
}

TEST(Database, AStageThatFailsRollsBack) {
  const std::string path = freshPath("rollback");
  Database db(path);
  std::int64_t task = 0;
  {
    Database::Transaction t(db);
    task = db.createTask(defaultScenario(), "t0");
    t.commit();
  }
  try {
    Database::Transaction t(db);
    db.storeToolPaths(task, randomPaths(2, 100, 1));
    throw std::runtime_error("the stage fails");
  } catch (const std::runtime_error&) {
  }
  EXPECT_TRUE(db.loadToolPaths(task).empty());
  EXPECT_EQ(db.tasks().size(), 1u);
}

TEST(Database, KilledInTheMiddleOfAStage) {
  const std::string path = freshPath("killed");
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // A first task completes; the second dies while its tool paths are being written. The child
    // never returns into the test framework.
    try {
      Database db(path);
      {
        Database::Transaction t(db);
        const std::int64_t done = db.createTask(defaultScenario(), "t1");
        db.storeToolPaths(done, randomPaths(2, 1000, 1));
        db.finishTask(done, "complete", "t1", "");
        t.commit();
      }
      std::int64_t task = 0;
      {
        Database::Transaction t(db);
        task = db.createTask(defaultScenario(), "t2");
        t.commit();
      }
      Database::Transaction t(db);
      for (int i = 0; i < 1000; ++i) {
        db.storeToolPaths(task, randomPaths(1, 20000, i));
        // Rows of the stage are written and not committed: the parent may kill now.
        const char byte = 1;
        if (i == 0 && write(ready[1], &byte, 1) != 1) _exit(2);
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child: %s\n", e.what());
      _exit(4);
    }
    _exit(3);  // not reached: the parent kills first
  }
  close(ready[1]);  // a child that dies early closes the pipe: the read fails, it never hangs
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1);  // inside the stage, its first rows written
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGKILL);

  Database db(path, false);
  EXPECT_EQ(db.integrityCheck(), "ok");
  EXPECT_EQ(db.foreignKeyViolations(), 0);
  const auto tasks = db.tasks();
  ASSERT_EQ(tasks.size(), 2u);
  EXPECT_EQ(tasks[0].status, "complete");
  EXPECT_EQ(db.loadToolPaths(tasks[0].id).size(), 2u);
  EXPECT_EQ(tasks[1].status, "interrupted");  // never marked complete, and its process is gone
  EXPECT_TRUE(db.loadToolPaths(tasks[1].id).empty());
}

TEST(Database, NotAnSqliteFileIsLeftAlone) {
  const std::string path = freshPath("text");
  std::ofstream(path) << "robot program, not a database\n";
  try {
    Database db(path);
    FAIL() << "opened";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": not an SQLite database (expected the header 'SQLite format 3')");
  }
  EXPECT_EQ(readBytes(path), "robot program, not a database\n");
}

TEST(Database, ACalibrationRowRoundTripsAndATaskWithoutOneHasNone) {
  const std::string path = freshPath("calibration");
  Database db(path);
  const std::int64_t a = db.createTask(Scenario{}, "2026-12-18T00:00:00Z");
  const std::int64_t b = db.createTask(Scenario{}, "2026-12-18T00:00:01Z");
  CalibrationRow r;
  r.robot_report = "/cal/report.json";
  r.robot_urdf = "/cal/calibrated.urdf";
  r.robot_urdf_sha256 = std::string(64, 'a');
  r.robot_rms_after_mm = 0.0293;
  r.robot_identified = 27;
  r.label = "robot calibrated.urdf (sha256 aaaaaaaaaaaa)";  // no die: its columns stay NULL
  db.storeCalibration(a, r);
  const auto back = db.loadCalibration(a);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->robot_urdf, r.robot_urdf);
  EXPECT_EQ(back->robot_identified, 27);
  EXPECT_DOUBLE_EQ(back->robot_rms_after_mm, 0.0293);
  EXPECT_EQ(back->die_report, "");
  EXPECT_EQ(back->label, r.label);
  EXPECT_FALSE(db.loadCalibration(b));
  r.robot_urdf_sha256 = "short";  // the schema's CHECK
  EXPECT_ANY_THROW(db.storeCalibration(b, r));
}

// The robot's export settings (robot.export) go with the task, bit for bit: props export reads
// them from the database as the run's export stage does; a task stored without them says so.
TEST(Database, ExportSettingsRoundTripWithTheTask) {
  const std::string path = freshPath("export_settings");
  Database db(path);
  const std::int64_t a = db.createTask(Scenario{}, "2026-12-24T00:00:00Z");
  const std::int64_t b = db.createTask(Scenario{}, "2026-12-24T00:00:01Z");
  const std::int64_t c = db.createTask(Scenario{}, "2026-12-24T00:00:02Z");
  const std::vector<double> ppd = {1234.56789, 0.1 + 0.2, 1e-3, 2000, 987.654321, 1.0 / 3.0};
  db.storeExportSettings(a, ppd);
  db.storeExportSettings(b, {});
  EXPECT_EQ(db.loadExportSettings(a), ppd);
  EXPECT_EQ(db.loadExportSettings(b), std::vector<double>{});
  EXPECT_FALSE(db.loadExportSettings(c));  // stored before schema 10, or by no devices stage
  EXPECT_THROW(db.loadExportSettings(c + 1), InputError);
}

TEST(Database, NewerSchemaIsRefusedAndLeftUntouched) {
  const std::string path = freshPath("newer");
  { Database db(path); }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "PRAGMA journal_mode = DELETE; PRAGMA user_version = 99;", nullptr,
                         nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  const std::string before = readBytes(path);
  try {
    Database db(path);
    FAIL() << "opened";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": database schema version 99 is newer than this program's (" +
                  std::to_string(db::schemaVersion()) + "); it was left untouched");
  }
  EXPECT_EQ(readBytes(path), before);
}

TEST(Database, VersionOneFilesMigrateWithTheirData) {
  // A file made by the version-1 program keeps its task and gains the run columns.
  const std::string path = freshPath("v1");
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, db::migrations()[0].c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw,
                         "INSERT INTO task (scenario_name, scenario_file, status, started_utc) "
                         "VALUES ('old', 'old.yaml', 'complete', 'T'); PRAGMA user_version = 1;",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  Database db(path);
  EXPECT_EQ(db.schemaVersion(), 10);
  ASSERT_EQ(db.tasks().size(), 1u);
  EXPECT_EQ(db.tasks()[0].scenario_name, "old");
  EXPECT_EQ(db.integrityCheck(), "ok");
}

TEST(Database, RunsStoreSamplesAndFailedSegments) {
  const std::string path = freshPath("run");
  Database db(path);
  Database::Transaction t(db);
  const std::int64_t task = db.createTask(defaultScenario(), "T");
  std::vector<RunSample> samples(3);
  for (int i = 0; i < 3; ++i) {
    samples[i].t_s = 0.001 * (i + 1);
    samples[i].kind = MoveKind::kPolish;
    samples[i].force_n = 20.0 + i;
    samples[i].contacts = i;
  }
  RunValidation v;
  v.failed.push_back({0, 1, 4, 9, 0.1, 0.2, 100, 0.1, "contact loss", 0.0, ""});
  db.storeRun(task, 0.001, 0.003, 0.0001, samples, v, "{}");
  t.commit();
  std::ostringstream csv;
  db.exportCsv(task, "run_sample", csv);
  const std::string rows = csv.str();
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 4);
  std::ostringstream seg;
  db.exportCsv(task, "run_failed_segment", seg);
  EXPECT_NE(seg.str().find("contact loss"), std::string::npos);
  EXPECT_EQ(db.foreignKeyViolations(), 0);
}

TEST(Database, ExportRowsKeepWhatWasWrittenAndWhetherItWasValidated) {
  const std::string path = freshPath("export");
  Database db(path);
  std::int64_t task = 0;
  {
    Database::Transaction t(db);
    task = db.createTask(defaultScenario(), "T");
    t.commit();
  }
  ExportRow r;
  r.language = "rapid";
  r.main_file = "/x/rapid/default.mod";
  r.out_dir = "/x/rapid";
  r.files_json = R"([{"name":"default.mod","sha256":"ab"}])";
  r.sha256 = std::string(64, 'a');
  r.created_utc = "T";
  r.forced = true;
  r.points = 12;
  r.max_pos_err_m = 1e-9;
  {
    Database::Transaction t(db);
    r.id = db.storeExport(task, r);
    t.commit();
  }
  const std::vector<ExportRow> rows = db.loadExports(task);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].language, "rapid");
  EXPECT_EQ(rows[0].files_json, r.files_json);
  EXPECT_FALSE(rows[0].validated);
  EXPECT_TRUE(rows[0].forced);
  EXPECT_EQ(rows[0].calibration, "none");
  EXPECT_EQ(rows[0].points, 12);
  EXPECT_DOUBLE_EQ(rows[0].max_pos_err_m, 1e-9);
  // A SHA-256 that is not 64 hex digits long is refused by the schema.
  r.sha256 = "short";
  Database::Transaction t(db);
  EXPECT_THROW(db.storeExport(task, r), InputError);
}

TEST(Database, SamplesOfVersionTwoFilesExportBesideCompactOnes) {
  // A version-2 file keeps its run_sample rows; a run stored after the migration goes into
  // compact blocks; export-csv gives both in run_sample's columns, -0 as 0 and no contact as
  // empty cells, as SQLite gives its REAL columns back.
  const std::string path = freshPath("v2");
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  for (int v = 0; v < 2; ++v) {
    ASSERT_EQ(sqlite3_exec(raw, db::migrations()[v].c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
  }
  ASSERT_EQ(sqlite3_exec(raw,
                         "INSERT INTO task (scenario_name, scenario_file, status, started_utc) "
                         "VALUES ('old', 'old.yaml', 'complete', 'T');"
                         "INSERT INTO run (task_id, substep_s, force_target_n, force_tolerance_n) "
                         "VALUES (1, 0.001, 20, 5);"
                         "INSERT INTO run_sample (run_id, i, t_s, path_index, force_n, "
                         "lateral_force_n, compression_m, contacts, pass, kind, cmd_x_m, cmd_y_m, "
                         "cmd_z_m, tcp_x_m, tcp_y_m, tcp_z_m, spring_force_n, contact_x_m, "
                         "contact_y_m, contact_z_m, joint_error_rad) VALUES (1, 0, 0.001, 4, "
                         "-0.0, 0.5, 0.005, 0, 1, 1, 1.25, 0, 0.75, 1.25, 0, 0.75, 20, NULL, NULL, "
                         "NULL, 1e-07); PRAGMA user_version = 2;",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  Database db(path);
  EXPECT_EQ(db.schemaVersion(), 10);
  std::vector<RunSample> samples(2);
  samples[0].t_s = 0.001;
  samples[0].global_point = 4;
  samples[0].force_n = -0.0;
  samples[0].lateral_force_n = 0.5;
  samples[0].compression_m = 0.005;
  samples[0].pass = 1;
  samples[0].kind = MoveKind::kPolish;
  samples[0].p_WC_cmd = samples[0].p_WC = Vec3(1.25, 0, 0.75);
  samples[0].spring_force_n = 20;
  samples[0].joint_error_rad = 1e-7;
  samples[1] = samples[0];
  samples[1].contacts = 2;
  samples[1].p_W_contact = Vec3(1.0 / 3.0, 0.1, 0.2);
  {
    Database::Transaction t(db);
    db.storeRun(1, 0.001, 0.002, 0.0, samples, RunValidation{}, "{}");
    t.commit();
  }
  std::ostringstream csv;
  db.exportCsv(1, "run_sample", csv);
  const std::string old_row =
      "1,0,0.001,4,0,0.5,0.0050000000000000001,0,1,1,1.25,0,0.75,1.25,0,"
      "0.75,20,,,,9.9999999999999995e-08\n";
  EXPECT_EQ(csv.str(),
            "run_id,i,t_s,path_index,force_n,lateral_force_n,compression_m,contacts,pass,kind,"
            "cmd_x_m,cmd_y_m,cmd_z_m,tcp_x_m,tcp_y_m,tcp_z_m,spring_force_n,contact_x_m,"
            "contact_y_m,contact_z_m,joint_error_rad\n" +
                old_row + "2" + old_row.substr(1) +
                "2,1,0.001,4,0,0.5,0.0050000000000000001,2,1,1,1.25,0,0.75,1.25,0,0.75,20,"
                "0.33333333333333331,0.10000000000000001,0.20000000000000001,"
                "9.9999999999999995e-08\n");
  const TaskDetail d = db.taskDetail(1);
  const auto counted = std::find_if(d.row_counts.begin(), d.row_counts.end(),
                                    [](const auto& c) { return c.first == "run_sample"; });
  ASSERT_NE(counted, d.row_counts.end());
  EXPECT_EQ(counted->second, 3);
}

TEST(Database, FourProcessesOpenANewFileAtOnce) {
  // Schema creation and migration are serialised across processes: four processes released
  // together on a file that does not exist yet all open it and store a task, twenty times over.
  for (int round = 0; round < 20; ++round) {
    const std::string path = freshPath("concurrent" + std::to_string(round));
    int go[2];
    ASSERT_EQ(pipe(go), 0);
    std::vector<pid_t> children;
    for (int c = 0; c < 4; ++c) {
      const pid_t pid = fork();
      ASSERT_GE(pid, 0);
      if (pid == 0) {
        close(go[1]);
        char x;
        if (read(go[0], &x, 1) != 1) _exit(2);  // released when the parent closes the pipe
        try {
          Database db(path);
          Database::Transaction t(db);
          db.createTask(defaultScenario(), "T");
          t.commit();
        } catch (const std::exception& e) {
          std::fprintf(stderr, "child: %s\n", e.what());
          _exit(1);
        }
        _exit(0);
      }
      children.push_back(pid);
    }
    close(go[0]);
    const char release[4] = {1, 1, 1, 1};
    ASSERT_EQ(write(go[1], release, 4), 4);
    close(go[1]);
    for (pid_t pid : children) {
      int status = 0;
      ASSERT_EQ(waitpid(pid, &status, 0), pid);
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "round " << round;
    }
    Database db(path, false);
    EXPECT_EQ(db.schemaVersion(), db::schemaVersion());
    EXPECT_EQ(db.tasks().size(), 4u) << "round " << round;
    EXPECT_EQ(db.integrityCheck(), "ok");
  }
}

TEST(Database, AStageHoldsTheWriteLockFromItsStart) {
  // A stage's transaction takes the write lock when it begins (BEGIN IMMEDIATE): another process
  // cannot commit inside it and waits, so the stage never finds its reads stale when it writes.
  const std::string path = freshPath("immediate");
  Database(path).tasks();  // the file, created and migrated
  int go[2], done[2];
  ASSERT_EQ(pipe(go), 0);
  ASSERT_EQ(pipe(done), 0);
  // The other process is forked before this one opens the database (a connection must not be
  // carried across fork).
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(go[1]);
    close(done[0]);
    char x;
    if (read(go[0], &x, 1) != 1) _exit(3);
    try {
      Database other(path);
      Database::Transaction u(other);
      other.createTask(defaultScenario(), "other");
      u.commit();
    } catch (...) {
      _exit(1);
    }
    const char byte = 1;
    _exit(write(done[1], &byte, 1) == 1 ? 0 : 2);
  }
  close(go[0]);
  close(done[1]);
  {
    Database db(path);
    Database::Transaction t(db);
    const std::size_t before = db.tasks().size();  // a read inside the stage
    const char byte = 1;
    ASSERT_EQ(write(go[1], &byte, 1), 1);
    // For a second the other process must not get through (it waits on the lock).
    pollfd p{done[0], POLLIN, 0};
    EXPECT_EQ(poll(&p, 1, 1000), 0) << "another process committed inside the stage";
    db.createTask(defaultScenario(), "stage");
    t.commit();
    EXPECT_EQ(before, 0u);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(Database(path).tasks().size(), 2u);
}

TEST(Database, UnwritablePathsAreClearErrors) {
  EXPECT_THROW(Database("/no/such/folder/props.db"), InputError);
  EXPECT_THROW(Database("/proc/props.db"), InputError);  // a folder nobody may create files in
  EXPECT_THROW(Database(freshPath("absent"), false), InputError);
}

}  // namespace
}  // namespace props
