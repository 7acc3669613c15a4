// The `props` program as a user runs it: exit codes, what it prints, what it writes, and that bad
// input writes nothing.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include "cli_harness.h"

namespace {

using namespace props_cli;
const std::string kData = PROPS_TEST_DATA;
const std::string kNachi = kSource + "/models/robots/nachi7601/urdf/nachi7601.urdf";

fs::path scratch(const std::string& name) {
  return scratchPath("props_cli_", name);
}

TEST(Cli, HelpAndVersion) {
  const Result help = props("--help");
  EXPECT_EQ(help.status, 0);
  for (const char* cmd : {"info", "fk", "run"}) EXPECT_TRUE(has(help.out, cmd)) << help.out;
  const Result version = props("--version");
  EXPECT_EQ(version.status, 0);
  EXPECT_TRUE(has(version.out, "props ")) << version.out;
  EXPECT_NE(props("").status, 0);  // a subcommand is required
  EXPECT_NE(props("frobnicate").status, 0);
}

TEST(Cli, InfoShowsNonIntersectingWristAxesOfTheNachi) {
  const Result text = props("info " + kNachi);
  ASSERT_EQ(text.status, 0) << text.out;
  EXPECT_TRUE(has(text.out, "d(4,5) = 0.035000 m, d(5,6) = 0.020000 m, d(4,6) = 0.060415 m"))
      << text.out;
  EXPECT_TRUE(has(text.out, "the last three axes do not meet in a point")) << text.out;
  const Result json = props("info --json " + kNachi);
  ASSERT_EQ(json.status, 0) << json.out;
  for (const char* key : {"\"wrist_axis_distances_m\"", "\"spherical_wrist\": false", "\"joints\"",
                          "\"b_m\"", "\"polyhedra\"", "\"velocity\""}) {
    EXPECT_TRUE(has(json.out, key)) << key;
  }
}

TEST(Cli, InfoOnAScenario) {
  const Result r = props("info scenarios/default.yaml");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(has(r.out, "scenario default")) << r.out;
  EXPECT_TRUE(has(r.out, "robot nachi7601")) << r.out;
}

TEST(Cli, FkPrintsFullPrecisionPoses) {
  const fs::path in = scratch("joints.csv");
  std::ofstream(in) << "q1,q2,q3,q4,q5,q6\n0,0,0,0,0,0\n0.1,-0.2,0.3,-0.4,0.5,-0.6\n";
  const Result r = props("fk --urdf " + kNachi + " --joints " + in.string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::istringstream lines(r.out);
  std::string header, zero, other;
  std::getline(lines, header);
  std::getline(lines, zero);
  std::getline(lines, other);
  EXPECT_EQ(header, "x,y,z,qw,qx,qy,qz");
  // At zero the tip is tool0 on the J6 axis: (1.095, 0.025, 1.675), z along base x.
  double v[7];
  ASSERT_EQ(std::sscanf(zero.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf", v, v + 1, v + 2, v + 3, v + 4,
                        v + 5, v + 6),
            7)
      << zero;
  EXPECT_NEAR(v[0], 1.095, 1e-12);
  EXPECT_NEAR(v[1], 0.025, 1e-12);
  EXPECT_NEAR(v[2], 1.675, 1e-12);
  EXPECT_NEAR(v[3], std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(v[5], std::sqrt(0.5), 1e-12);
  EXPECT_GT(other.size(), 7u * 17u) << "full double precision";
}

TEST(Cli, FkWritesOutFileAndRejectsBadRowsWritingNothing) {
  const fs::path out = scratch("fk_out.csv");
  const Result bad =
      props("fk --urdf " + kNachi + " --joints " + kData + "/bad_joints.csv --out " + out.string());
  EXPECT_NE(bad.status, 0);
  EXPECT_TRUE(has(bad.out, "bad_joints.csv:3: expected 6 values, got 3")) << bad.out;
  EXPECT_FALSE(fs::exists(out));
  const fs::path in = scratch("joints_ok.csv");
  std::ofstream(in) << "q1,q2,q3,q4,q5,q6\n0,0,0,0,0,0\n";
  const Result ok =
      props("fk --urdf " + kNachi + " --joints " + in.string() + " --out " + out.string());
  ASSERT_EQ(ok.status, 0) << ok.out;
  EXPECT_TRUE(fs::exists(out));
  const fs::path wrong_header = scratch("joints_hdr.csv");
  std::ofstream(wrong_header) << "a,b\n0,0\n";
  const Result hdr = props("fk --urdf " + kNachi + " --joints " + wrong_header.string());
  EXPECT_NE(hdr.status, 0);
  EXPECT_TRUE(has(hdr.out, "joints_hdr.csv:1: expected the header 'q1,q2,q3,q4,q5,q6'")) << hdr.out;
}

TEST(Cli, BadUrdfsFailWithTheirMessage) {
  struct Case {
    std::string file, message;
  };
  for (const Case& c :
       {Case{"missing_mesh.urdf", "missing_mesh.urdf:13: link 'link_1' collision mesh"},
        Case{"malformed.urdf", "malformed XML"},
        Case{"two_arms.urdf", "the tip link is ambiguous"}}) {
    const Result r = props("info " + kData + "/" + c.file);
    EXPECT_EQ(r.status, 1) << c.file;
    EXPECT_TRUE(has(r.out, "props: error: ")) << r.out;
    EXPECT_TRUE(has(r.out, c.message)) << r.out;
  }
  // fk with a bad URDF writes no output file.
  const fs::path out = scratch("fk_bad_urdf.csv");
  const fs::path in = scratch("joints_one.csv");
  std::ofstream(in) << "q1\n0\n";
  const Result fk = props("fk --urdf " + kData + "/missing_mesh.urdf --joints " + in.string() +
                          " --out " + out.string());
  EXPECT_EQ(fk.status, 1) << fk.out;
  EXPECT_FALSE(fs::exists(out));
  const Result chain = props("info " + kNachi + " --base link_4 --tip link_2");
  EXPECT_EQ(chain.status, 1);
  EXPECT_TRUE(has(chain.out, "no chain from base link 'link_4' to tip link 'link_2'")) << chain.out;
}

TEST(Cli, RunWritesItsSummaryIntoTheRunFolder) {
  const fs::path dir = scratch("run_default");
  const fs::path db = scratch("run_default.db");
  const Result r =
      props("run scenarios/default.yaml --db " + db.string() + " --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  // The end of the run on one screen: points per face, validated, exported.
  EXPECT_TRUE(has(r.out, "props run: polish points: ")) << r.out;
  EXPECT_TRUE(has(r.out, "per face (polished/requested): ")) << r.out;
  EXPECT_TRUE(has(r.out, "props run: validated\n")) << r.out;
  EXPECT_TRUE(has(r.out, "props run: exported krl (")) << r.out;
  std::ifstream in(dir / "summary.json");
  std::stringstream ss;
  ss << in.rdbuf();
  for (const char* key :
       {"\"scenario\"", "\"cell\"", "\"cell_bbox_m\"", "\"tcp_at_home_in_world\"", "\"stages\""}) {
    EXPECT_TRUE(has(ss.str(), key)) << key;
  }
  EXPECT_TRUE(has(ss.str(), "\"task_id\": 1")) << ss.str();
  // The collision stage checked the program and wrote what it found.
  EXPECT_TRUE(has(ss.str(), "\"name\": \"collision\"")) << ss.str();
  const std::string collisions = readAll(dir / "collisions.json");
  EXPECT_TRUE(has(collisions, "\"configurations_checked\"")) << collisions;
  EXPECT_TRUE(has(collisions, "\"moves_checked\"")) << collisions;
  // The default program clears the cell: the leaning ball works the fillets with the spindle
  // out of the pocket.
  EXPECT_TRUE(has(collisions, "\"configurations_colliding\": 0,")) << collisions.substr(0, 2000);
  EXPECT_TRUE(has(collisions, "\"moves_colliding\": 0,")) << collisions.substr(0, 2000);
  // A second run into the same, now full, folder is refused and leaves it as it was.
  const Result again =
      props("run scenarios/default.yaml --db " + db.string() + " --out " + dir.string());
  EXPECT_NE(again.status, 0);
  EXPECT_TRUE(has(again.out, "exists and is not empty")) << again.out;
  // Another run is a new task; the first stays complete.
  const fs::path dir2 = scratch("run_irb");
  ASSERT_EQ(
      props("run scenarios/irb2400.yaml --db " + db.string() + " --out " + dir2.string()).status,
      0);
  const Result tasks = props("db " + db.string() + " tasks --json");
  ASSERT_EQ(tasks.status, 0) << tasks.out;
  EXPECT_TRUE(has(tasks.out, "\"scenario\": \"default\"")) << tasks.out;
  const nlohmann::json rows = nlohmann::json::parse(tasks.out);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["validated"], true) << rows[0];
  EXPECT_EQ(rows[0]["validation"], "validated");
  EXPECT_EQ(rows[0]["exports"], 6);  // the default scenario's outputs.export: all
  EXPECT_EQ(rows[0]["run_dir"], fs::absolute(dir).lexically_normal().string());
  const Result plain = props("db " + db.string() + " tasks");
  EXPECT_TRUE(has(plain.out, "1  complete  validated  6-exports  default")) << plain.out;
  EXPECT_TRUE(has(tasks.out, "\"scenario\": \"irb2400\"")) << tasks.out;
  EXPECT_FALSE(has(tasks.out, "\"running\"")) << tasks.out;
  const Result show = props("db " + db.string() + " show 1 --json");
  EXPECT_TRUE(has(show.out, "\"robot_joint\": 6")) << show.out;
  EXPECT_TRUE(has(show.out, "\"cell_part\": 2")) << show.out;
  const Result csv = props("db " + db.string() + " export-csv 2 robot_joint");
  EXPECT_EQ(csv.out.substr(0, 20), "robot_id,k,name,type") << csv.out;
  const Result bad_table = props("db " + db.string() + " export-csv 2 passwords");
  EXPECT_EQ(bad_table.status, 1);
  EXPECT_TRUE(has(bad_table.out, "table 'passwords': expected one of task, robot"))
      << bad_table.out;
  const Result no_task = props("db " + db.string() + " show 99");
  EXPECT_EQ(no_task.status, 1);
  EXPECT_TRUE(has(no_task.out, "no task 99")) << no_task.out;
  const fs::path text = scratch("not_a.db");
  std::ofstream(text) << "hello\n";
  const Result not_db = props("db " + text.string() + " tasks");
  EXPECT_EQ(not_db.status, 1);
  EXPECT_TRUE(has(not_db.out, "not an SQLite database")) << not_db.out;
}

TEST(Cli, RunReportsAProgramThatCollides) {
  // A post stands in the robot's base: every configuration collides; the run completes, the
  // collision stage fails and names the pair, and the terminal says so.
  const fs::path dir = scratch("run_colliding_post");
  const fs::path db = scratch("run_colliding_post.db");
  const Result r =
      props("run " + kData + "/colliding_post.yaml --db " + db.string() + " --out " + dir.string());
  // No validated program: exit 3, the folder and the task complete all the same.
  ASSERT_EQ(r.status, 3) << r.out;
  EXPECT_TRUE(has(r.out, "props run: collision: ")) << r.out;
  EXPECT_TRUE(has(r.out, "props run: NOT validated: the collision check failed (")) << r.out;
  const Result tasks = props("db " + db.string() + " tasks --json");
  ASSERT_EQ(tasks.status, 0) << tasks.out;
  const nlohmann::json rows = nlohmann::json::parse(tasks.out);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0]["status"], "complete");
  EXPECT_EQ(rows[0]["validated"], false);
  EXPECT_EQ(rows[0]["exports"], 0);
  EXPECT_EQ(rows[0]["run_dir"], fs::absolute(dir).lexically_normal().string());
  const std::string summary = readAll(dir / "summary.json");
  EXPECT_TRUE(has(summary, "\"name\": \"collision\"")) << summary;
  EXPECT_TRUE(has(summary, "\"status\": \"failed\"")) << summary;
  const std::string collisions = readAll(dir / "collisions.json");
  EXPECT_TRUE(has(collisions, " vs post#")) << collisions.substr(0, 2000);
  EXPECT_FALSE(has(collisions, "\"configurations_colliding\": 0,")) << collisions.substr(0, 2000);
}

TEST(Cli, PlanWritesTheMarksAndTheGoodPath) {
  const fs::path dir = scratch("plan_default");
  const Result r =
      props("plan " + kSource + "/scenarios/default.yaml --out " + dir.string() + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  for (const char* key :
       {"points", "free", "colliding", "unreachable", "coverage_requested", "coverage_free", "runs",
        "repairs", "repairs_solved", "repair_ms_p50", "repair_ms_p95", "repair_ms_max",
        "final_colliding_configurations", "final_checked_configurations", "air_time_s",
        "cycle_time_s", "plan_time_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["final_colliding_configurations"], 0);
  EXPECT_EQ(j["free"].get<long>() + j["colliding"].get<long>() + j["unreachable"].get<long>(),
            j["points"].get<long>());
  const std::string marks = readAll(dir / "marks.csv");
  EXPECT_EQ(marks.rfind("face,pass,idx,x,y,z,mark,reason\n", 0), 0u);
  EXPECT_EQ(std::count(marks.begin(), marks.end(), '\n'), j["points"].get<long>() + 1);
  const std::string good = readAll(dir / "good_path.csv");
  EXPECT_EQ(good.rfind("t_s,kind,path,point,q1,q2,q3,q4,q5,q6,x,y,z,qw,qx,qy,qz\n", 0), 0u);
  EXPECT_EQ(std::count(good.begin(), good.end(), '\n'), j["knots"].get<long>() + 1);
  // The same seed: the same good path, byte for byte; a folder in use is refused.
  const fs::path again = scratch("plan_default_again");
  ASSERT_EQ(props("plan " + kSource + "/scenarios/default.yaml --out " + again.string()).status, 0);
  EXPECT_EQ(readAll(again / "good_path.csv"), good);
  const Result busy = props("plan " + kSource + "/scenarios/default.yaml --out " + dir.string());
  EXPECT_EQ(busy.status, 1);
  EXPECT_TRUE(has(busy.out, "exists and is not empty")) << busy.out;
  const Result typo = props("plan " + kSource + "/scenarios/default.yaml --planner rrt --out " +
                            scratch("plan_typo").string());
  EXPECT_EQ(typo.status, 1);
  EXPECT_TRUE(has(typo.out, "--planner: expected rrtconnect, bitrrt, lazyprm or prm, got 'rrt'"))
      << typo.out;
}

TEST(Cli, PlanMarksTheSurfaceGrid) {
  const fs::path dir = scratch("plan_grid");
  const Result r =
      props("plan " + kSource + "/scenarios/obstacle.yaml --grid --grid-spacing 0.01 " + "--out " +
            dir.string() + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  const nlohmann::json& g = j["grid"];
  ASSERT_TRUE(g.is_object()) << r.out;
  EXPECT_GT(g["points"].get<long>(), 100);
  EXPECT_EQ(g["free"].get<long>() + g["colliding"].get<long>() + g["unreachable"].get<long>(),
            g["points"].get<long>());
  EXPECT_GT(g["colliding"].get<long>(), 0);  // the wall beside the post
  const std::string marks = readAll(dir / "grid_marks.csv");
  EXPECT_EQ(std::count(marks.begin(), marks.end(), '\n'), g["points"].get<long>() + 1);
  EXPECT_TRUE(has(marks, "fixture_post")) << marks.substr(0, 2000);
}

TEST(Cli, PlanRefusesAHomeThatCollidesNamingThePair) {
  const Result r = props("plan " + kData + "/colliding_post.yaml --out " +
                         scratch("plan_colliding_post").string());
  EXPECT_EQ(r.status, 3) << r.out;
  EXPECT_TRUE(has(r.out, "the arm's home configuration collides: ")) << r.out;
  EXPECT_TRUE(has(r.out, " vs post#")) << r.out;
}

TEST(Cli, WorkThatWouldNeedGigabytesIsRefusedBeforeItStarts) {
  // A step-over of 1 nm: about 10^10 polish points. Refused with the parameters and the size,
  // before anything is planned or written.
  const fs::path work = scratch("huge_work");
  fs::create_directories(work);
  std::string text = readAll(fs::path(kSource) / "scenarios/default.yaml");
  text.replace(text.find("step_over_mm: 5"), 15, "step_over_mm: 0.000001");
  for (std::size_t at = text.find("../models"); at != std::string::npos;
       at = text.find("../models")) {
    text.replace(at, 9, kSource + "/models");
  }
  std::ofstream(work / "huge.yaml") << text;
  const Result r = props("run " + (work / "huge.yaml").string() + " --out " +
                         (work / "run").string() + " --db " + (work / "props.db").string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(has(r.out, "step_over_m 1e-09 and spacing_m 0.002 would make about 1.3e+10 points"))
      << r.out;
  EXPECT_TRUE(has(r.out, "the limit is 10,000,000")) << r.out;
  EXPECT_FALSE(fs::exists(work / "run"));
  EXPECT_FALSE(fs::exists(work / "props.db"));
  const Result grid =
      props("toolpath " + kSource + "/models/dies/phone_cover/phone_cover.step --pattern zigzag " +
            "--stepover 0.005 --spacing 0.002 --approach-height 0.02 --feed 0.03 --faces 22 " +
            "--grid-spacing 1e-6 --grid-out " + (work / "grid.csv").string() + " --out " +
            (work / "points.csv").string());
  EXPECT_EQ(grid.status, 1) << grid.out;
  EXPECT_TRUE(has(grid.out, "grid spacing 1e-06 m would make about")) << grid.out;
  EXPECT_FALSE(fs::exists(work / "grid.csv"));
}

TEST(Cli, BadScenariosFailAndWriteNothing) {
  for (const char* file : {"unknown_key.yaml", "wrong_type.yaml", "missing_file.yaml"}) {
    const fs::path dir = scratch(std::string("run_") + file);
    const fs::path db = scratch(std::string("run_") + file + ".db");
    const Result r =
        props("run " + kData + "/" + file + " --db " + db.string() + " --out " + dir.string());
    EXPECT_EQ(r.status, 1) << file << ": " << r.out;
    EXPECT_TRUE(has(r.out, std::string(file) + ":")) << r.out;
    EXPECT_FALSE(fs::exists(dir)) << file;
    EXPECT_FALSE(fs::exists(db)) << file;
  }
}

TEST(Cli, IkSolvesPosesFromFkAndMarksTheUnreachable) {
  // Poses made by `props fk` are solved by `props ik`; a pose 6 m away is ok = 0.
  const fs::path joints = scratch("ik_joints.csv");
  std::ofstream(joints)
      << "q1,q2,q3,q4,q5,q6\n0.1,0.2,0.3,0.4,0.5,0.6\n-0.5,0.4,-0.3,1.0,-0.7,2.0\n";
  const fs::path poses = scratch("ik_poses.csv");
  ASSERT_EQ(
      props("fk --urdf " + kNachi + " --joints " + joints.string() + " --out " + poses.string())
          .status,
      0);
  std::ofstream(poses, std::ios::app) << "6,0,1,1,0,0,0\n";
  const fs::path out = scratch("ik_out.csv");
  const Result r =
      props("ik --urdf " + kNachi + " --poses " + poses.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream in(out);
  std::string header, a, b, c;
  std::getline(in, header);
  std::getline(in, a);
  std::getline(in, b);
  std::getline(in, c);
  EXPECT_EQ(header, "ok,q1,q2,q3,q4,q5,q6,iters,us");
  EXPECT_EQ(a.substr(0, 2), "1,");
  EXPECT_EQ(b.substr(0, 2), "1,");
  EXPECT_EQ(c.substr(0, 2), "0,");
  // Path mode with a seed and a configuration name.
  const fs::path seed = scratch("ik_seed.csv");
  std::ofstream(seed) << "q1,q2,q3,q4,q5,q6\n0.1,0.2,0.3,0.4,0.5,0.6\n";
  const Result path =
      props("ik --urdf " + kNachi + " --poses " + poses.string() + " --seed-joints " +
            seed.string() + " --path --config front-up-noflip --out " + out.string());
  EXPECT_EQ(path.status, 0) << path.out;
}

TEST(Cli, IkBadInputWritesNothing) {
  const fs::path out = scratch("ik_bad_out.csv");
  const fs::path poses = scratch("ik_bad_poses.csv");
  std::ofstream(poses) << "x,y,z,qw,qx,qy,qz\n1,0,1,2,0,0,0\n";
  const Result quat =
      props("ik --urdf " + kNachi + " --poses " + poses.string() + " --out " + out.string());
  EXPECT_EQ(quat.status, 1);
  EXPECT_TRUE(has(quat.out, "pose 1: expected a unit quaternion")) << quat.out;
  std::ofstream(poses) << "x,y,z,qw,qx,qy,qz\n1,0,1,1,0,0,0\n";
  const Result config = props("ik --urdf " + kNachi + " --poses " + poses.string() +
                              " --config upside-down --out " + out.string());
  EXPECT_EQ(config.status, 1);
  EXPECT_TRUE(has(config.out, "--config 'upside-down': expected one of front-up-noflip"))
      << config.out;
  const fs::path seeds = scratch("ik_bad_seeds.csv");
  std::ofstream(seeds) << "q1,q2,q3,q4,q5,q6\n0,0,0,0,0,0\n0,0,0,0,0,0\n";
  std::ofstream(poses) << "x,y,z,qw,qx,qy,qz\n1,0,1,1,0,0,0\n1,0,1,1,0,0,0\n1,0,1,1,0,0,0\n";
  const Result count = props("ik --urdf " + kNachi + " --poses " + poses.string() +
                             " --seed-joints " + seeds.string() + " --out " + out.string());
  EXPECT_EQ(count.status, 1);
  EXPECT_TRUE(has(count.out, "expected 1 seed row or one per pose (3), got 2")) << count.out;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, IkBenchPrintsTheProtocolsFields) {
  const Result r = props("ik-bench --urdf " + kNachi + " --samples 50 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* key :
       {"\"samples\"", "\"solve_rate\"", "\"mean_us\"", "\"p50_us\"", "\"p99_us\"",
        "\"mean_iters\"", "\"max_pos_err_m\"", "\"max_rot_err_rad\"", "\"path_steps\"",
        "\"path_failures\"", "\"path_jumps\"", "\"path_max_step_ratio\"", "\"path_us_per_step\"",
        "\"kdl_lma_solve_rate\"", "\"kdl_lma_mean_us\""}) {
    EXPECT_TRUE(has(r.out, key)) << key;
  }
  EXPECT_TRUE(has(r.out, "\"path_failures\": 0")) << r.out;
  EXPECT_TRUE(has(r.out, "\"path_jumps\": 0")) << r.out;
}

TEST(Cli, IkConvergenceWritesCsvAndPng) {
  const fs::path dir = scratch("ik_convergence");
  const Result r = props("ik-convergence --urdf " + kNachi + " --samples 10 --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(dir / "ik_convergence.csv"));
  ASSERT_TRUE(fs::exists(dir / "ik_convergence.png"));
  std::ifstream png(dir / "ik_convergence.png", std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  std::ifstream csv(dir / "ik_convergence.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 10);  // header and the criteria 1e-2 ... 1e-10
}

// --- The die and its tool paths ---

const std::string kPhone = kSource + "/models/dies/phone_cover/phone_cover.step";

TEST(Cli, ImportPrintsTheIssuesFields) {
  const Result r = props("import " + kPhone + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* key : {"\"faces\": 23", "\"bspline_faces\"", "\"trimmed_faces\"", "\"area_m2\"",
                          "\"bbox_m\"", "\"triangles\"", "\"mesh_max_dev_m\""}) {
    EXPECT_TRUE(has(r.out, key)) << key << "\n" << r.out;
  }
  const Result missing = props("import /no/such/die.step");
  EXPECT_EQ(missing.status, 1);
  EXPECT_TRUE(has(missing.out, "/no/such/die.step: cannot open")) << missing.out;
}

TEST(Cli, ToolpathWritesTheCsvAndRejectsBadFacesWritingNothing) {
  const fs::path out = scratch("toolpath.csv");
  const std::string common =
      " --pattern zigzag --stepover 0.005 --spacing 0.002 --approach-height 0.02 --feed 0.03 ";
  const Result r =
      props("toolpath " + kPhone + " --faces 22,7" + common + "--out " + out.string() + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* key :
       {"\"points\"", "\"passes\"", "\"path_length_m\"", "\"air_move_length_m\"", "\"coverage\""}) {
    EXPECT_TRUE(has(r.out, key)) << key << "\n" << r.out;
  }
  const std::string csv = readAll(out);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "seq,face,pass,idx,kind,x,y,z,nx,ny,nz,feed");
  for (const char* kind : {",approach,", ",polish,", ",retract,", ",link,"}) {
    EXPECT_TRUE(has(csv, kind)) << kind;
  }
  const fs::path bad = scratch("bad_toolpath.csv");
  const Result range =
      props("toolpath " + kPhone + " --faces 3,40" + common + "--out " + bad.string());
  EXPECT_EQ(range.status, 1);
  EXPECT_TRUE(has(range.out, "face 40 is out of range (the die has 23 faces, 0 to 22)"))
      << range.out;
  EXPECT_FALSE(fs::exists(bad));
  const Result pattern = props("toolpath " + kPhone +
                               " --pattern wiggle --stepover 0.005 "
                               "--spacing 0.002 --approach-height 0.02 --feed 0.03 --out " +
                               bad.string());
  EXPECT_EQ(pattern.status, 1);
  EXPECT_TRUE(has(pattern.out, "--pattern: expected zigzag, oneway, contour or spiral"))
      << pattern.out;
  EXPECT_FALSE(fs::exists(bad));
  // A mesh has no exact surfaces to plan on.
  const fs::path stl = scratch("part.stl");
  std::ofstream(stl) << "solid p\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                        "vertex 0 1 0\nendloop\nendfacet\nendsolid p\n";
  const Result mesh = props("toolpath " + stl.string() + common + "--out " + bad.string());
  EXPECT_EQ(mesh.status, 1);
  EXPECT_TRUE(has(mesh.out, "no exact surfaces")) << mesh.out;
  EXPECT_FALSE(fs::exists(bad));
}

TEST(Cli, RunPlansAndStoresTheToolPaths) {
  const fs::path dir = scratch("run_paths");
  const fs::path db = scratch("run_paths.db");
  const Result r =
      props("run scenarios/default.yaml --db " + db.string() + " --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string summary = readAll(dir / "summary.json");
  EXPECT_TRUE(has(summary, "\"toolpaths\"")) << summary;
  EXPECT_TRUE(has(summary, "\"format\": \"step\"")) << summary;
  const std::string csv = readAll(dir / "toolpath.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "seq,face,pass,idx,kind,x,y,z,nx,ny,nz,feed");
  const Result show = props("db " + db.string() + " show 1 --json");
  EXPECT_TRUE(has(show.out, "\"die_face\": 23")) << show.out;
  EXPECT_TRUE(has(show.out, "\"tool_path\": 17")) << show.out;  // walls, fillets and floor
  // The good path: a mark per polish point, a good_path per run, its knots as points.
  const nlohmann::json j = nlohmann::json::parse(show.out.substr(show.out.find('{')));
  const nlohmann::json s = nlohmann::json::parse(summary);
  nlohmann::json plan;
  for (const auto& stage : s["stages"]) {
    if (stage["name"] == "trajectory") plan = stage["good_path"];
  }
  ASSERT_FALSE(plan.is_null()) << summary;
  const std::string rows = j.dump();
  EXPECT_TRUE(has(rows, "\"collision_mark\":" + std::to_string(plan["points"].get<long>())))
      << rows;
  EXPECT_TRUE(has(rows, "\"good_path\":" + std::to_string(plan["runs"].get<long>()))) << rows;
  EXPECT_EQ(plan["final_colliding_configurations"], 0);
  const std::string marks = readAll(dir / "marks.csv");
  EXPECT_EQ(std::count(marks.begin(), marks.end(), '\n'), plan["points"].get<long>() + 1);
}

TEST(Cli, RunWithATruncatedDieWritesNothing) {
  const fs::path work = scratch("bad_die");
  fs::create_directories(work);
  const std::string cube = readAll(kSource + "/models/dies/rounded_cube/single_rounded_cube.iges");
  std::ofstream(work / "cut.iges", std::ios::binary) << cube.substr(0, cube.size() / 2);
  std::string scenario = readAll(kSource + "/scenarios/default.yaml");
  const std::string from = "../models/dies/phone_cover/phone_cover.step";
  scenario.replace(scenario.find(from), from.size(), (work / "cut.iges").string());
  const std::string urdf = "../models/robots";
  scenario.replace(scenario.find(urdf), urdf.size(), kSource + "/models/robots");
  std::ofstream(work / "s.yaml") << scenario;
  const Result r = props("run " + (work / "s.yaml").string() + " --db " + (work / "x.db").string() +
                         " --out " + (work / "run").string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(has(r.out, "cut.iges:198: truncated IGES file")) << r.out;
  EXPECT_FALSE(fs::exists(work / "run"));
  EXPECT_FALSE(fs::exists(work / "x.db"));
}

// A die 3 m beyond reach: the trajectory stage fails fast with the first point and its reason,
// the run goes on to its end (the gate is in the data: exit 0, the task complete, the stage
// failed in summary.json), and nothing follows a trajectory that is not there.
TEST(Cli, ADieOutOfReachFailsItsTrajectoryStageFast) {
  const fs::path work = scratch("far_die");
  fs::create_directories(work);
  std::string scenario = readAll(kSource + "/scenarios/default.yaml");
  for (const std::string from : {"../models/dies", "../models/robots"}) {
    scenario.replace(scenario.find(from), from.size(), kSource + from.substr(2));
  }
  const std::string at = "pose: {xyz_m: [1.25, 0.0, 0.75]";
  ASSERT_NE(scenario.find(at), std::string::npos);
  scenario.replace(scenario.find(at), at.size(), "pose: {xyz_m: [4.25, 0.0, 0.75]");
  std::ofstream(work / "far.yaml") << scenario;
  const std::string db = (work / "x.db").string();
  const fs::path run = work / "run";
  const Result r =
      props("run " + (work / "far.yaml").string() + " --db " + db + " --out " + run.string());
  EXPECT_EQ(r.status, 3) << r.out;  // a complete task, but no program: a script can tell
  EXPECT_TRUE(has(r.out, "props run: NOT validated: it has no trajectory the arm can follow"))
      << r.out;
  EXPECT_TRUE(has(r.out, "trajectory: none of the 3735 polish points can be worked")) << r.out;
  EXPECT_TRUE(has(r.out, "(first: face 11 pass 0 point 1, out of reach by 2.15 m")) << r.out;
  const nlohmann::json summary = nlohmann::json::parse(readAll(run / "summary.json"));
  std::map<std::string, std::string> status;
  for (const auto& stage : summary["stages"]) status[stage["name"]] = stage["status"];
  EXPECT_EQ(status["trajectory"], "failed");
  EXPECT_EQ(status["physics"], "skipped");
  EXPECT_EQ(status["export"], "skipped");
  const nlohmann::json tasks = nlohmann::json::parse(props("db " + db + " tasks --json").out);
  ASSERT_EQ(tasks.size(), 1u);
  EXPECT_EQ(tasks[0]["status"], "complete");
  EXPECT_EQ(tasks[0]["error"], "");
}

}  // namespace

TEST(Cli, SimulateRefusesBadInputWritingNothing) {
  const fs::path dir = scratch("simulate_bad");
  const std::string db = (dir / "props.db").string();
  const Result missing = props("simulate tests/data/missing_file.yaml --db " + db);
  EXPECT_EQ(missing.status, 1) << missing.out;
  const Result rate = props("simulate scenarios/default.yaml --substep-hz 0 --db " + db);
  EXPECT_EQ(rate.status, 2) << rate.out;
  EXPECT_TRUE(has(rate.out, "--substep-hz")) << rate.out;
  EXPECT_FALSE(fs::exists(db));
}

TEST(Cli, SimulateTheDefaultScenario) {
  // The whole stage on the default die at 200 Hz (quick): the JSON keys, `validated` a boolean
  // that agrees with the exit status (0 validated, 3 not), and the run folder's two files.
  const fs::path dir = scratch("simulate_default");
  const Result r = props("simulate scenarios/default.yaml --substep-hz 200 --json --out " +
                         (dir / "run").string() + " --db " + (dir / "props.db").string());
  ASSERT_TRUE(r.status == 0 || r.status == 3) << r.out;
  const std::string json = r.out.substr(r.out.find('{'));
  for (const char* key :
       {"\"samples\"", "\"sim_time_s\"", "\"wall_time_s\"", "\"real_time_factor\"",
        "\"force_target_n\"", "\"force_band_n\"", "\"force_mean_n\"", "\"force_rms_err_n\"",
        "\"force_max_err_n\"", "\"in_band_fraction\"", "\"contact_loss_samples\"",
        "\"spring_model_rms_err_n\"", "\"failed_segments\""}) {
    EXPECT_TRUE(has(json, key)) << key;
  }
  EXPECT_TRUE(has(json, r.status == 0 ? "\"validated\": true" : "\"validated\": false")) << json;
  EXPECT_TRUE(fs::exists(dir / "run" / "run.samples"));
  EXPECT_TRUE(fs::exists(dir / "run" / "run.json"));
  EXPECT_TRUE(fs::exists(dir / "run" / "trajectory.csv"));
}

// The metrics of a physics run that do not depend on the machine or the database.
nlohmann::json machineFree(nlohmann::json m) {
  for (const char* key : {"wall_time_s", "real_time_factor", "run_id", "task_id", "run_dir",
                          "files", "passes", "trajectory_sha256"}) {
    m.erase(key);
  }
  return m;
}

TEST(Cli, RunAndSimulateFollowOneTrajectory) {
  // props run is the whole pipeline; props simulate the same with fewer stages. Every stage that
  // follows the trajectory names the same trajectory.csv by its SHA-256, and the physics metrics
  // of both commands are identical for the same scenario.
  const fs::path dir = scratch("run_physics");
  const Result r = props("run scenarios/default.yaml --out " + (dir / "run").string() + " --db " +
                         (dir / "props.db").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json summary = nlohmann::json::parse(readAll(dir / "run" / "summary.json"));
  const std::string sha = sha256sum(dir / "run" / "trajectory.csv");
  EXPECT_EQ(summary["trajectory_sha256"], sha);
  std::set<std::string> followed;
  for (const auto& stage : summary["stages"]) {
    const std::string status = stage["status"];
    EXPECT_TRUE(status == "ok" || status == "failed" || status == "skipped" ||
                status == "not_validated")
        << stage.dump();
    if (stage.contains("trajectory_sha256")) {
      EXPECT_EQ(stage["trajectory_sha256"], sha) << stage.dump();
      followed.insert(stage["name"].get<std::string>());
    }
  }
  EXPECT_EQ(followed,
            (std::set<std::string>{"trajectory", "collision", "physics", "export", "images"}));
  EXPECT_TRUE(summary["physics"].contains("spring_model_rms_err_n")) << summary["physics"];
  EXPECT_TRUE(fs::exists(dir / "run" / "run.samples"));
  EXPECT_TRUE(fs::exists(dir / "run" / "run.json"));
  EXPECT_FALSE(fs::exists(dir / "run" / "run.csv"));  // on request (--csv) only

  const Result sim = props("simulate scenarios/default.yaml --json --out " +
                           (dir / "sim").string() + " --db " + (dir / "props.db").string());
  ASSERT_TRUE(sim.status == 0 || sim.status == 3) << sim.out;
  const nlohmann::json metrics = nlohmann::json::parse(sim.out.substr(sim.out.find('{')));
  EXPECT_EQ(metrics["trajectory_sha256"], sha);
  EXPECT_EQ(machineFree(metrics), machineFree(summary["physics"]));
  // The same folder layout, but for the stages simulate does not run.
  const nlohmann::json sim_summary = nlohmann::json::parse(readAll(dir / "sim" / "summary.json"));
  EXPECT_EQ(sim_summary["trajectory_sha256"], sha);
  EXPECT_EQ(readAll(dir / "sim" / "trajectory.csv"), readAll(dir / "run" / "trajectory.csv"));
  EXPECT_EQ(readAll(dir / "sim" / "toolpath.csv"), readAll(dir / "run" / "toolpath.csv"));
  EXPECT_EQ(readAll(dir / "sim" / "run.samples"), readAll(dir / "run" / "run.samples"));
}

TEST(Cli, ProgressIsDrawnOnATerminalOnly) {
  // On a terminal (script(1) gives the command one) a progress line names the stage; --quiet
  // and a pipe get none.
  const fs::path dir = scratch("progress");
  const std::string run = kExe + " simulate scenarios/default.yaml --substep-hz 100 --db " +
                          (dir / "props.db").string() + " --out ";
  const Result tty =
      props_cli::shell("script -qec \"" + run + (dir / "a").string() + "\" /dev/null");
  EXPECT_TRUE(has(tty.out, "\r\033[Kprops: physics ")) << tty.out.substr(0, 300);
  const Result quiet =
      props_cli::shell("script -qec \"" + run + (dir / "b").string() + " --quiet\" /dev/null");
  EXPECT_TRUE(has(quiet.out, "props simulate: ")) << quiet.out.substr(0, 300);
  EXPECT_FALSE(has(quiet.out, "props: physics")) << quiet.out.substr(0, 300);
  const Result piped = props("simulate scenarios/default.yaml --substep-hz 100 --db " +
                             (dir / "props.db").string() + " --out " + (dir / "c").string());
  EXPECT_TRUE(has(piped.out, "props simulate: ")) << piped.out.substr(0, 300);
  EXPECT_FALSE(has(piped.out, "\r")) << piped.out.substr(0, 300);
}

TEST(Cli, SampleCsvIsTheDatabasesAndTheFolders) {
  // run.csv on request (--csv) and `props db export-csv TASK run_sample` give the same numbers
  // as the compact storage they come from.
  const fs::path dir = scratch("simulate_csv");
  const Result r = props("simulate scenarios/default.yaml --substep-hz 100 --csv --out " +
                         (dir / "run").string() + " --db " + (dir / "props.db").string());
  ASSERT_TRUE(r.status == 0 || r.status == 3) << r.out;
  const Result csv = props("db " + (dir / "props.db").string() + " export-csv 1 run_sample");
  ASSERT_EQ(csv.status, 0) << csv.out.substr(0, 400);
  std::istringstream db_rows(csv.out), file_rows(readAll(dir / "run" / "run.csv"));
  std::string a, b;
  std::getline(db_rows, a);
  EXPECT_EQ(a,
            "run_id,i,t_s,path_index,force_n,lateral_force_n,compression_m,contacts,pass,kind,"
            "cmd_x_m,cmd_y_m,cmd_z_m,tcp_x_m,tcp_y_m,tcp_z_m,spring_force_n,contact_x_m,"
            "contact_y_m,contact_z_m,joint_error_rad");
  std::getline(file_rows, b);
  auto cells = [](const std::string& line) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) c.push_back(cell);
    return c;
  };
  std::size_t rows = 0;
  while (std::getline(db_rows, a) && std::getline(file_rows, b)) {
    const auto x = cells(a), y = cells(b);
    ASSERT_GE(x.size(), 21u) << a;
    ASSERT_GE(y.size(), 21u) << b;
    EXPECT_EQ(x[1], std::to_string(rows));
    EXPECT_EQ(std::stod(x[2]), std::stod(y[0]));    // t_s
    EXPECT_EQ(x[3], y[3]);                          // path_index
    EXPECT_EQ(std::stod(x[4]), std::stod(y[6]));    // force_n
    EXPECT_EQ(std::stod(x[13]), std::stod(y[17]));  // tcp_x_m
    ++rows;
  }
  EXPECT_GT(rows, 1000u);
  EXPECT_FALSE(std::getline(db_rows, a)) << a;
  EXPECT_FALSE(std::getline(file_rows, b)) << b;
}
