// props calibrate simulate|robot|die: the interface, its files and its refusals.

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
  const Result sim = props_cli::props("calibrate simulate --urdf " + kKr6 +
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

  const Result cal = props_cli::props("calibrate robot --urdf " + kKr6 + " --measurements " +
                           (d / "measurements.csv").string() + " --validate " +
                           (d / "validation.csv").string() +
                           " --target-xyz-mm 40,30,60 --json --out " + (d / "out").string());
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

TEST(CalibrateCli, BadInputIsRefusedWithItsPlace) {
  const fs::path d = fresh("bad");
  Result r = props_cli::props("calibrate simulate --urdf " + kKr6 + " --poses 10 --select o5 --out " +
                   (d / "s").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(has(r.out, "--select: expected o1, o4 or random, got 'o5'")) << r.out;
  EXPECT_FALSE(fs::exists(d / "s" / "true.urdf"));

  std::ofstream(d / "m.csv") << "q1,q2,q3,q4,q5,q6,x,y,z\n0,0,0,0,0,0,1,2,3\n0,0,0,0,0,0,1,2\n";
  r = props_cli::props("calibrate robot --urdf " + kKr6 + " --measurements " + (d / "m.csv").string() +
            " --out " + (d / "o").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(has(r.out, (d / "m.csv").string() + ":3")) << r.out;
  EXPECT_FALSE(fs::exists(d / "o" / "calibrated.urdf"));

  r = props_cli::props("calibrate robot --urdf " + kKr6 + " --measurements " + (d / "m.csv").string() +
            " --target-xyz-mm 1,2 --out " + (d / "o").string());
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
  const Result r = props_cli::props("calibrate die --die models/dies/phone_cover/phone_cover.step --points " +
                         (d / "points.csv").string() +
                         " --guess-xyz-m 1.25,0,0.75 --guess-rpy-deg 0,0,0 --probe-radius-mm 2"
                         " --json --out " + (d / "pose.yaml").string());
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
  const Result flat = props_cli::props("calibrate die --die models/dies/phone_cover/phone_cover.step "
                            "--points " + (d / "flat.csv").string() + " --out " +
                            (d / "flat.yaml").string());
  EXPECT_EQ(flat.status, 3) << flat.out;
  EXPECT_TRUE(has(flat.out, "cannot fix the pose")) << flat.out;
  EXPECT_TRUE(has(flat.out, "translation along")) << flat.out;
  EXPECT_FALSE(fs::exists(d / "flat.yaml"));
}

}  // namespace
}  // namespace props
