// props calibrate simulate|robot|die: the interface, its files and its refusals.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli/cli_harness.h"
#include "twin/cad/die_model.h"
#include "twin/calibration/die_registration.h"

namespace props {
namespace {

using namespace props_cli;

const std::string kKr6 =
    "models/robots/ros-industrial_kuka_experimental/kuka_kr6_support/urdf/kr6r900sixx.urdf";

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("props_calibrate_cli_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(CalibrateCli, SimulateThenCalibrateTheKr6) {
  // The simulator's files feed the calibration; the calibrated URDF loads as a robot.
  const fs::path d = fresh("kr6");
  const Result sim =
      props_cli::props("calibrate simulate --urdf " + kKr6 +
                       " --errors-mm 1 --errors-deg 0.1 --zero-offsets-deg 0.1 --noise-mm 0.02"
                       " --poses 40 --select o4 --seed 3 --candidates 300"
                       " --validation-poses 200 --target-xyz-mm 40,30,60 --out " +
                       d.string());
  ASSERT_EQ(sim.status, 0) << sim.out;
  for (const char* f : {"true.urdf", "measurements.csv", "validation.csv", "simulation.json"}) {
    EXPECT_TRUE(fs::exists(d / f)) << f;
  }
  std::string header;
  std::getline(std::ifstream(d / "measurements.csv") >> std::ws, header);
  EXPECT_EQ(header, "q1,q2,q3,q4,q5,q6,x,y,z");

  const Result cal = props_cli::props(
      "calibrate robot --urdf " + kKr6 + " --measurements " + (d / "measurements.csv").string() +
      " --validate " + (d / "validation.csv").string() + " --target-xyz-mm 40,30,60 --json --out " +
      (d / "out").string());
  ASSERT_EQ(cal.status, 0) << cal.out;
  const auto j = nlohmann::json::parse(cal.out);
  for (const char* key : {"rms_before_mm", "rms_after_mm", "max_after_mm", "identified", "fixed",
                          "cond", "o1", "o4"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["identified"].size(), 27u);
  EXPECT_GT(j["rms_before_mm"].get<double>(), 1.0);
  EXPECT_LT(j["rms_after_mm"].get<double>(), 0.06);
  EXPECT_LT(j["validation"]["mean_after_mm"].get<double>(), 0.05);
  EXPECT_LT(j["validation"]["max_after_mm"].get<double>(), 0.15);
  EXPECT_EQ(nlohmann::json::parse(readAll(d / "out" / "report.json")), j);
  const Result info = props_cli::props("info " + (d / "out" / "calibrated.urdf").string());
  EXPECT_EQ(info.status, 0) << info.out;
}

TEST(CalibrateCli, PosesInACellAvoidItsParts) {
  // With --scenario the candidates are checked against the cell (table, stand, die, tool): some
  // of the draws are refused, which the robot alone would not refuse.
  const fs::path d = fresh("cell");
  Result r = props_cli::props(
      "calibrate simulate --scenario scenarios/kr6.yaml --poses 20"
      " --candidates 100 --validation-poses 0 --seed 4 --out " +
      (d / "cell").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(props_cli::has(r.out, "collision-free in the cell")) << r.out;
  const auto cell = nlohmann::json::parse(props_cli::readAll(d / "cell" / "simulation.json"));
  r = props_cli::props("calibrate simulate --urdf " + kKr6 +
                       " --poses 20 --candidates 100 --validation-poses 0 --seed 4 --out " +
                       (d / "alone").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto alone = nlohmann::json::parse(props_cli::readAll(d / "alone" / "simulation.json"));
  EXPECT_TRUE(cell["in_cell"].get<bool>());
  EXPECT_FALSE(alone["in_cell"].get<bool>());
  EXPECT_GT(cell["draws"].get<long>(), alone["draws"].get<long>());
}

TEST(CalibrateCli, BadInputIsRefusedWithItsPlace) {
  const fs::path d = fresh("bad");
  Result r = props_cli::props("calibrate simulate --urdf " + kKr6 +
                              " --poses 10 --select o5 --out " + (d / "s").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(has(r.out, "--select: expected o1, o4 or random, got 'o5'")) << r.out;
  EXPECT_FALSE(fs::exists(d / "s" / "true.urdf"));

  std::ofstream(d / "m.csv") << "q1,q2,q3,q4,q5,q6,x,y,z\n0,0,0,0,0,0,1,2,3\n0,0,0,0,0,0,1,2\n";
  r = props_cli::props("calibrate robot --urdf " + kKr6 + " --measurements " +
                       (d / "m.csv").string() + " --out " + (d / "o").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(has(r.out, (d / "m.csv").string() + ":3")) << r.out;
  EXPECT_FALSE(fs::exists(d / "o" / "calibrated.urdf"));

  r = props_cli::props("calibrate robot --urdf " + kKr6 + " --measurements " +
                       (d / "m.csv").string() + " --target-xyz-mm 1,2 --out " + (d / "o").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(has(r.out, "--target-xyz-mm: expected three numbers x,y,z, got '1,2'")) << r.out;

  std::ofstream(d / "p.csv") << "x,y\n0,0\n";
  r = props_cli::props("calibrate die --die models/dies/phone_cover/phone_cover.step --points " +
                       (d / "p.csv").string() + " --out " + (d / "pose.yaml").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(has(r.out, (d / "p.csv").string())) << r.out;
  EXPECT_FALSE(fs::exists(d / "pose.yaml"));
}

TEST(CalibrateCli, TheDiesPoseFromProbedPoints) {
  // Points probed (simulated) on the phone cover placed 4 mm and 3 degrees from its model: the
  // pose block written is the true one; points on one flat face are refused as degenerate.
  const DieModel die = importDie(kSource + "/models/dies/phone_cover/phone_cover.step");
  std::vector<Vec3> p_D, n_D;
  probePlan(die, 24, 0.006, p_D, n_D);
  const Iso3 truth = poseFromXyzRpy(Vec3(1.254, -0.003, 0.752), Vec3(0.0, 0.0, 0.05236));
  const fs::path d = fresh("die");
  {
    std::ofstream f(d / "points.csv");
    f << "x,y,z\n";
    f.precision(17);
    for (const Vec3& p : simulatedProbePoints(p_D, n_D, truth, 0.002, 1e-5, 7)) {
      f << p.x() << "," << p.y() << "," << p.z() << "\n";
    }
  }
  const Result r =
      props_cli::props("calibrate die --die models/dies/phone_cover/phone_cover.step --points " +
                       (d / "points.csv").string() +
                       " --guess-xyz-m 1.25,0,0.75 --guess-rpy-deg 0,0,0 --probe-radius-mm 2"
                       " --json --out " +
                       (d / "pose.yaml").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["xyz_m"][0].get<double>(), 1.254, 3e-5);
  EXPECT_NEAR(j["xyz_m"][1].get<double>(), -0.003, 3e-5);
  EXPECT_NEAR(j["xyz_m"][2].get<double>(), 0.752, 3e-5);
  EXPECT_NEAR(j["rpy_deg"][2].get<double>(), 3.0, 0.02);
  EXPECT_TRUE(j["degenerate"].empty());
  EXPECT_LE(j["iterations"].get<int>(), 20);
  EXPECT_TRUE(has(readAll(d / "pose.yaml"), "pose: {xyz_m: [1.2540"));

  // Only the points of the pocket's flat floor: refused, the free directions named, no pose.
  {
    std::ofstream f(d / "flat.csv");
    f << "x,y,z\n0.0,0.0,0.0\n0.05,0.0,0.0\n0.0,0.03,0.0\n-0.04,-0.02,0.0\n0.03,0.04,0.0\n";
  }
  const Result flat = props_cli::props(
      "calibrate die --die models/dies/phone_cover/phone_cover.step "
      "--points " +
      (d / "flat.csv").string() + " --out " + (d / "flat.yaml").string());
  EXPECT_EQ(flat.status, 3) << flat.out;
  EXPECT_TRUE(has(flat.out, "cannot fix the pose")) << flat.out;
  EXPECT_TRUE(has(flat.out, "translation along")) << flat.out;
  EXPECT_FALSE(fs::exists(d / "flat.yaml"));
}

}  // namespace
}  // namespace props

namespace props {
namespace {

// The default job's scenario text on the floor face only, with absolute paths and no images,
// and `extra` appended (top-level keys).
std::string floorJob(const std::string& name, const std::string& extra) {
  std::string text =
      props_cli::readAll(fs::path(props_cli::kSource) / "scenarios" / "default.yaml");
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  };
  replace("name: default", "name: " + name);
  replace("../models/robots", props_cli::kSource + "/models/robots");
  replace("../models/dies", props_cli::kSource + "/models/dies");
  replace("faces: [6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22]", "faces: [22]");
  replace("images: true", "images: false");
  replace("export: all", "export: [krl]");
  return text + "\n" + extra;
}

std::string poseText(const Iso3& X) {
  const Vec3 t = X.translation() * 1e3;
  const Vec3 r = rpyFromRotation(X.linear()) * (180.0 / M_PI);
  char buf[256];
  std::snprintf(buf, sizeof buf, "{xyz_mm: [%.6f, %.6f, %.6f], rpy_deg: [%.8f, %.8f, %.8f]}", t.x(),
                t.y(), t.z(), r.x(), r.y(), r.z());
  return buf;
}

TEST(CalibrateCli, TheClosedLoopInTheTwin) {
  // The real cell stands in as a true robot (props calibrate simulate: 1 mm / 0.1 deg origin
  // errors, 0.1 deg zero offsets) and a die 5 mm and 2 degrees from its model. The program
  // planned on the models fails the force gate there; planned on the calibrated robot and the
  // registered die, it validates, and its export names the calibration.
  const fs::path d = fresh("loop");
  const std::string nachi = "models/robots/nachi7601/urdf/nachi7601.urdf";
  Result r = props_cli::props("calibrate simulate --urdf " + nachi +
                              " --poses 50 --seed 5 --target-xyz-mm 40,30,60"
                              " --validation-poses 0 --out " +
                              (d / "cal").string());
  ASSERT_EQ(r.status, 0) << r.out;
  r = props_cli::props("calibrate robot --urdf " + nachi + " --measurements " +
                       (d / "cal" / "measurements.csv").string() +
                       " --target-xyz-mm 40,30,60 --out " + (d / "cal" / "out").string());
  ASSERT_EQ(r.status, 0) << r.out;

  // The die where it really is, probed at 24 planned points (0.01 mm noise).
  const Iso3 X_WD_model = poseFromXyzRpy(Vec3(1.25, 0.0, 0.75), Vec3::Zero());
  const Iso3 error = poseFromXyzRpy(Vec3(0.003, -0.004, 0.0), Vec3(0.0, 0.0, 2.0 * M_PI / 180.0));
  const Iso3 X_WD_true = X_WD_model * error;
  const DieModel die = importDie(props_cli::kSource + "/models/dies/phone_cover/phone_cover.step");
  std::vector<Vec3> p_D, n_D;
  probePlan(die, 24, 0.006, p_D, n_D);
  {
    std::ofstream f(d / "probed.csv");
    f << "x,y,z\n";
    f.precision(17);
    for (const Vec3& p : simulatedProbePoints(p_D, n_D, X_WD_true, 0.0, 1e-5, 3)) {
      f << p.x() << "," << p.y() << "," << p.z() << "\n";
    }
  }
  r = props_cli::props("calibrate die --die models/dies/phone_cover/phone_cover.step --points " +
                       (d / "probed.csv").string() + " --guess-xyz-m 1.25,0,0.75 --out " +
                       (d / "die.yaml").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto reg = nlohmann::json::parse(props_cli::readAll(d / "die.json"));
  const Iso3 X_WD_reg =
      poseFromXyzRpy(Vec3(reg["xyz_m"][0], reg["xyz_m"][1], reg["xyz_m"][2]),
                     Vec3(reg["rpy_deg"][0], reg["rpy_deg"][1], reg["rpy_deg"][2]) * (M_PI / 180));
  EXPECT_LT((X_WD_reg.translation() - X_WD_true.translation()).norm(), 3e-5);

  const std::string true_robot = (d / "cal" / "true.urdf").string();
  // Uncorrected: planned on the nominal robot and the modelled die.
  std::ofstream(d / "uncorrected.yaml")
      << floorJob("uncorrected", "physics:\n  die_error: " + poseText(error) +
                                     "\n  robot_urdf: " + true_robot + "\n");
  const Result bad = props_cli::props("run " + (d / "uncorrected.yaml").string() + " --out " +
                                      (d / "run_uncorrected").string() + " --db " +
                                      (d / "runs.db").string() + " --quiet");
  // A run that made no validated program exits 3, and says why.
  EXPECT_EQ(bad.status, 3) << bad.out;
  EXPECT_TRUE(props_cli::has(bad.out, "props run: NOT validated: the physics gate failed"))
      << bad.out;
  EXPECT_TRUE(props_cli::has(bad.out, "failed segments: not exportable")) << bad.out;
  EXPECT_FALSE(fs::exists(d / "run_uncorrected" / "export"));

  // Corrected: planned on the calibrated robot and the registered die; the simulated world is the
  // same real cell (its die where it is, seen from the registered pose).
  std::ofstream(d / "corrected.yaml") << floorJob(
      "corrected", "calibration:\n  robot: " + (d / "cal" / "out" / "report.json").string() +
                       "\n  die: " + (d / "die.json").string() +
                       "\nphysics:\n  die_error: " + poseText(X_WD_reg.inverse() * X_WD_true) +
                       "\n  robot_urdf: " + true_robot + "\n");
  const Result good = props_cli::props("run " + (d / "corrected.yaml").string() + " --out " +
                                       (d / "run_corrected").string() + " --db " +
                                       (d / "runs.db").string() + " --quiet");
  ASSERT_EQ(good.status, 0) << good.out;
  EXPECT_TRUE(props_cli::has(good.out, "the robot is the calibrated")) << good.out;
  EXPECT_FALSE(props_cli::has(good.out, "not exportable")) << good.out;
  EXPECT_FALSE(props_cli::has(good.out, "not validated")) << good.out;
  const Result rows =
      props_cli::props("db " + (d / "runs.db").string() + " export-csv 2 calibration");
  ASSERT_EQ(rows.status, 0) << rows.out;
  EXPECT_TRUE(props_cli::has(rows.out, "robot calibrated.urdf (sha256 ")) << rows.out;
  EXPECT_TRUE(props_cli::has(rows.out, "die registered from 24 points")) << rows.out;
  const Result exports =
      props_cli::props("db " + (d / "runs.db").string() + " export-csv 2 export");
  EXPECT_TRUE(props_cli::has(exports.out, "robot calibrated.urdf (sha256 ")) << exports.out;
  const Result none =
      props_cli::props("db " + (d / "runs.db").string() + " export-csv 1 calibration");
  EXPECT_EQ(std::count(none.out.begin(), none.out.end(), '\n'), 1) << none.out;  // the header
  EXPECT_TRUE(
      props_cli::has(props_cli::readAll(d / "run_corrected" / "export" / "krl" / "corrected.src"),
                     "calibration robot calibrated.urdf"));
}

TEST(CalibrateCli, CalibrationFilesThatCannotBeTrustedAreRefused) {
  // A report naming a path instead of a file beside it, a calibrated URDF changed since, a
  // registration that left the pose free: each refused with its file, and no run folder made.
  const fs::path d = fresh("untrusted");
  std::ofstream(d / "calibrated.urdf") << props_cli::readAll(
      fs::path(props_cli::kSource) / "models/robots/nachi7601/urdf/nachi7601.urdf");
  auto report = [&](const std::string& urdf, const std::string& sha) {
    std::ofstream(d / "report.json")
        << "{\"calibrated_urdf\": \"" << urdf << "\", \"calibrated_urdf_sha256\": \"" << sha
        << "\", \"rms_after_mm\": 0.03, \"identified\": []}\n";
  };
  std::ofstream(d / "s.yaml") << floorJob("untrusted", "calibration:\n  robot: report.json\n");
  auto run = [&] {
    return props_cli::props("run " + (d / "s.yaml").string() + " --out " + (d / "run").string() +
                            " --db " + (d / "runs.db").string() + " --quiet");
  };
  report("../calibrated.urdf", std::string(64, '0'));
  Result r = run();
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(props_cli::has(r.out, "report.json: key 'calibrated_urdf'")) << r.out;
  report("calibrated.urdf", std::string(64, '0'));
  r = run();
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(props_cli::has(r.out, "has changed since the calibration")) << r.out;
  std::ofstream(d / "die.json") << "{\"degenerate\": [\"translation along (1, 0, 0)\"], "
                                   "\"converged\": true}\n";
  std::ofstream(d / "s.yaml") << floorJob("untrusted", "calibration:\n  die: die.json\n");
  r = run();
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(props_cli::has(r.out, "did not fix the die's pose")) << r.out;
  EXPECT_FALSE(fs::exists(d / "run"));
}

}  // namespace
}  // namespace props
