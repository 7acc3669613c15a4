// The physics stage of `props simulate` and `props run` (twin/app/simulate_stage.h): a die and
// its paths in the die frame are placed by the scenario's die pose, the run folder gets run.csv
// and run.json, the database the task and its run; a failing run names its passes.

#include "twin/app/simulate_stage.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/unit/physics_fixtures.h"
#include "twin/core/error.h"
#include "twin/db/database.h"
#include "twin/scenario/scenario_loader.h"
#include "twin/urdf/urdf_loader.h"

namespace props {
namespace {

namespace fs = std::filesystem;

struct Stage {
  Scenario s = loadScenario(std::string(PROPS_SOURCE_DIR) + "/scenarios/default.yaml");
  RobotModel robot = loadUrdfRobot(s.cell.robot.urdf_file, [this] {
    UrdfOptions o;
    o.base_link = s.cell.robot.base_link;
    o.tip_link = s.cell.robot.tip_link;
    return o;
  }());
  // The plate of the physics tests, seen from the die frame.
  Plate plate_D = [this] {
    Plate p = flatPlate(s.cell.die.X_WD.inverse() * Vec3(1.2, 0.0, 0.80));
    return p;
  }();

  SimulateStageOptions options(const std::string& name) const {
    SimulateStageOptions o;
    const fs::path dir = fs::temp_directory_path() / ("props_stage_" + name);
    fs::remove_all(dir);
    o.out = (dir / "run").string();
    o.db = (dir / "props.db").string();
    return o;
  }
};

std::string text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SimulateStage, WritesTheRunFolderAndTheDatabase) {
  const Stage st;
  const SimulateStageOptions o = st.options("ok");
  const SimulateStageResult r =
      runSimulateStage(st.s, st.robot, st.plate_D.mesh_W, {raster(st.plate_D, 2, {0, 0})}, o);
  EXPECT_TRUE(r.validated);
  for (const char* key :
       {"samples", "sim_time_s", "wall_time_s", "real_time_factor", "force_target_n",
        "force_band_n", "force_mean_n", "force_rms_err_n", "force_max_err_n", "in_band_fraction",
        "contact_loss_samples", "spring_model_rms_err_n", "validated", "failed_segments"}) {
    EXPECT_TRUE(r.metrics.contains(key)) << key;
  }
  EXPECT_TRUE(r.metrics["validated"].is_boolean());
  EXPECT_EQ(r.metrics["samples"].get<std::size_t>(), r.record.samples.size());
  const std::string csv = text(fs::path(o.out) / "run.csv");
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')),
            r.record.samples.size() + 1);
  EXPECT_EQ(nlohmann::json::parse(text(fs::path(o.out) / "run.json"))["validated"], true);
  Database db(o.db, false);
  const TaskDetail d = db.taskDetail(r.task);
  EXPECT_EQ(d.task.status, "complete");
  for (const auto& [table, rows] : d.row_counts) {
    if (table == "run") {
      EXPECT_EQ(rows, 1);
    } else if (table == "run_sample") {
      EXPECT_EQ(rows, static_cast<std::int64_t>(r.record.samples.size()));
    } else if (table == "run_failed_segment") {
      EXPECT_EQ(rows, 0);
    }
  }
}

TEST(SimulateStage, ADigInFailsWithItsPassNamed) {
  const Stage st;
  const SimulateStageOptions o = st.options("dig");
  const SimulateStageResult r =
      runSimulateStage(st.s, st.robot, st.plate_D.mesh_W, {raster(st.plate_D, 2, {0, -0.010})}, o);
  EXPECT_FALSE(r.validated);
  EXPECT_EQ(r.metrics["validated"], false);
  ASSERT_FALSE(r.metrics["failed_segments"].empty());
  for (const auto& f : r.metrics["failed_segments"]) EXPECT_EQ(f["pass"], 1);
}

TEST(SimulateStage, AFullRunFolderIsRefusedAndNothingIsWritten) {
  const Stage st;
  const SimulateStageOptions o = st.options("full");
  fs::create_directories(o.out);
  std::ofstream(fs::path(o.out) / "keep.txt") << "x";
  try {
    runSimulateStage(st.s, st.robot, st.plate_D.mesh_W, {raster(st.plate_D, 1, {0})}, o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), o.out + ": the run folder exists and is not empty");
  }
  EXPECT_FALSE(fs::exists(o.db));
}

}  // namespace
}  // namespace props
