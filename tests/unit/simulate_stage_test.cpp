// The pipeline of `props simulate` (twin/pipeline/pipeline.h) on a synthetic die: a die and its
// paths in the die frame are placed by the scenario's die pose, the run folder gets
// trajectory.csv, run.samples and run.json, the database the task and its run; a failing run
// names its passes.

#include "twin/pipeline/pipeline.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/unit/physics_fixtures.h"
#include "twin/core/error.h"
#include "twin/db/database.h"
#include "twin/db/sample_codec.h"
#include "twin/pipeline/stages.h"
#include "twin/pipeline/summary.h"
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

  RunOptions options(const std::string& name) const {
    RunOptions o;
    const fs::path dir = fs::temp_directory_path() / ("props_stage_" + name);
    fs::remove_all(dir);
    o.out = (dir / "run").string();
    o.db = (dir / "props.db").string();
    o.progress = false;
    return o;
  }

  // The job on the plate: its mesh as the die, the paths given in the die frame.
  RunJob job(const std::vector<ToolPath>& paths_D) const {
    RunJob j;
    j.scenario = s;
    j.robot = robot;
    j.die.mesh = plate_D.mesh_W;
    j.paths_W = toolPathsInWorld(paths_D, s.cell.die.X_WD);
    j.path_stats = toolPathStats(j.paths_W);
    return j;
  }

  std::unique_ptr<RunContext> simulate(const std::vector<ToolPath>& paths_D,
                                       const RunOptions& o) const {
    return runPipeline(job(paths_D), o, simulateStages());
  }
};

std::string text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A stage that throws (bad input found late, a renderer or ffmpeg gone, the disk full): the run
// stops, no run folder is published, and the task stays in the database as failed with the
// stage and the error; what the stages before it stored is kept, the record of the attempt.
class ThrowingStage : public props::Stage {
 public:
  const char* name() const override { return "boom"; }
  StageResult run(const RunContext&) override { throw InputError("video.mp4: ffmpeg is gone"); }
};

TEST(SimulateStage, AStageThatThrowsLeavesAFailedTaskThatSaysWhy) {
  const Stage st;
  const RunOptions o = st.options("throws");
  StageList stages;
  stages.push_back(makeDevicesStage());
  stages.push_back(std::make_unique<ThrowingStage>());
  EXPECT_THROW(runPipeline(st.job({raster(st.plate_D, 2, {0, 0})}), o, stages), InputError);
  EXPECT_FALSE(fs::exists(o.out));
  Database db(o.db, false);
  const std::vector<TaskRow> tasks = db.tasks();
  ASSERT_EQ(tasks.size(), 1u);
  EXPECT_EQ(tasks[0].status, "failed");
  EXPECT_EQ(tasks[0].error, "stage boom: video.mp4: ffmpeg is gone");
  EXPECT_EQ(tasks[0].run_dir, "");
  EXPECT_NE(tasks[0].robot_id, 0);  // the devices stage's rows
}

// A stage list whose order cannot work (the physics stage before the trajectory it follows, an
// export with no collision check before it) is refused before anything is written, naming the
// stage and what it lacks.
TEST(SimulateStage, AnOrderThatCannotWorkIsRefusedBeforeAnythingIsWritten) {
  const Stage st;
  const RunOptions o = st.options("order");
  StageList stages;
  stages.push_back(makeDevicesStage());
  stages.push_back(makeToolPathsStage());
  stages.push_back(makePhysicsStage());
  stages.push_back(makeTrajectoryStage());
  try {
    runPipeline(st.job({raster(st.plate_D, 2, {0, 0})}), o, stages);
    ADD_FAILURE() << "expected std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "the stage physics needs the trajectory, which no stage before it gives");
  }
  EXPECT_FALSE(fs::exists(o.out));
  EXPECT_FALSE(fs::exists(o.db));
  StageList no_check = simulateStages();
  no_check.push_back(makeExportStage());
  EXPECT_THROW(checkStageOrder(no_check), std::logic_error);
  EXPECT_NO_THROW(checkStageOrder(runStages()));
  EXPECT_NO_THROW(checkStageOrder(checkStages()));
}

TEST(SimulateStage, WritesTheRunFolderAndTheDatabase) {
  const Stage st;
  const RunOptions o = st.options("ok");
  const auto ctx = st.simulate({raster(st.plate_D, 2, {0, 0})}, o);
  const PhysicsReport* physics = ctx->report<PhysicsReport>();
  ASSERT_TRUE(physics);
  const RunRecord& record = physics->record;
  const nlohmann::json metrics = runMetricsJson(record);
  EXPECT_TRUE(record.validation.validated);
  for (const char* key :
       {"samples", "sim_time_s", "wall_time_s", "real_time_factor", "force_target_n",
        "force_band_n", "force_mean_n", "force_rms_err_n", "force_max_err_n", "in_band_fraction",
        "contact_loss_samples", "spring_model_rms_err_n", "validated", "failed_segments"}) {
    EXPECT_TRUE(metrics.contains(key)) << key;
  }
  EXPECT_TRUE(metrics["validated"].is_boolean());
  EXPECT_EQ(metrics["samples"].get<std::size_t>(), record.samples.size());
  // run.samples holds every sample, bit for bit.
  double substep = 0.0;
  const std::vector<RunSample> back =
      readSampleFile((fs::path(o.out) / "run.samples").string(), &substep);
  EXPECT_EQ(substep, record.substep_s);
  ASSERT_EQ(back.size(), record.samples.size());
  for (std::size_t i = 0; i < back.size(); i += 97) {
    EXPECT_EQ(back[i].t_s, record.samples[i].t_s);
    EXPECT_EQ(back[i].force_n, record.samples[i].force_n);
    EXPECT_EQ(back[i].p_WC, record.samples[i].p_WC);
    EXPECT_EQ(back[i].global_point, record.samples[i].global_point);
  }
  EXPECT_FALSE(fs::exists(fs::path(o.out) / "run.csv"));  // on request only
  EXPECT_EQ(nlohmann::json::parse(text(fs::path(o.out) / "run.json"))["validated"], true);
  Database db(o.db, false);
  const TaskDetail d = db.taskDetail(ctx->task);
  EXPECT_EQ(d.task.status, "complete");
  // Every table the run writes, by name: a table renamed or left out fails here.
  std::map<std::string, std::int64_t> rows(d.row_counts.begin(), d.row_counts.end());
  EXPECT_EQ(rows.at("run"), 1);
  EXPECT_EQ(rows.at("run_sample"), static_cast<std::int64_t>(record.samples.size()));
  EXPECT_EQ(rows.at("run_failed_segment"), 0);
  EXPECT_EQ(rows.at("tool_path"), 1);
  EXPECT_EQ(rows.at("robot_joint"), 6);
}

TEST(SimulateStage, ADigInFailsWithItsPassNamed) {
  const Stage st;
  const RunOptions o = st.options("dig");
  const auto ctx = st.simulate({raster(st.plate_D, 2, {0, -0.010})}, o);
  const PhysicsReport* physics = ctx->report<PhysicsReport>();
  ASSERT_TRUE(physics);
  const nlohmann::json metrics = runMetricsJson(physics->record);
  EXPECT_EQ(metrics["validated"], false);
  EXPECT_EQ(ctx->records.back().name, "physics");
  EXPECT_EQ(ctx->records.back().outcome.status, StageStatus::kNotValidated);
  ASSERT_FALSE(metrics["failed_segments"].empty());
  for (const auto& f : metrics["failed_segments"]) EXPECT_EQ(f["pass"], 1);
}

TEST(SimulateStage, AFullRunFolderIsRefusedAndNothingIsWritten) {
  const Stage st;
  const RunOptions o = st.options("full");
  fs::create_directories(o.out);
  std::ofstream(fs::path(o.out) / "keep.txt") << "x";
  try {
    st.simulate({raster(st.plate_D, 1, {0})}, o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), o.out + ": the run folder exists and is not empty");
  }
  EXPECT_FALSE(fs::exists(o.db));
}

TEST(SimulateStage, KilledRunsStagingFoldersAreRemovedAfterADay) {
  // A run killed before it published leaves ".<name>.partial<pid>" beside the run folders; the
  // next run there removes those older than a day and leaves younger ones (a run in progress).
  const Stage st;
  const RunOptions o = st.options("stale");
  const fs::path parent = fs::path(o.out).parent_path();
  fs::create_directories(parent / ".old.partial12345");
  fs::create_directories(parent / ".young.partial12346");
  fs::last_write_time(parent / ".old.partial12345",
                      fs::file_time_type::clock::now() - std::chrono::hours(25));
  st.simulate({raster(st.plate_D, 1, {0})}, o);
  EXPECT_FALSE(fs::exists(parent / ".old.partial12345"));
  EXPECT_TRUE(fs::exists(parent / ".young.partial12346"));
  EXPECT_TRUE(fs::exists(fs::path(o.out) / "summary.json"));
}

}  // namespace
}  // namespace props
