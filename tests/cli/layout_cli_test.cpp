// props layout as a user meets it: the default job's die in the far corner of a table moved out
// of reach (scenarios/layout/default_corner.yaml) is placed where every point is worked, the
// placement is written as a scenario block and applied to a copy that runs with every path
// followed; bad input is refused with its place and writes nothing.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_harness.h"

namespace {

using namespace props_cli;

fs::path scratch(const std::string& name) {
  return scratchPath("props_layout_", name);
}

TEST(LayoutCli, TheCornerDieIsPlacedWhereEveryPointIsWorkedAndTheAppliedScenarioRuns) {
  const fs::path dir = scratch("corner");
  const Result r = props(
      "layout scenarios/layout/default_corner.yaml --grid-mm 100 "
      "--yaw-step-deg 45 --apply --json --out " +
      dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["placements_evaluated"].get<long>(), j["grid_placements"].get<long>());
  EXPECT_GT(j["eval_ms_mean"].get<double>(), 0.0);
  EXPECT_LT(j["given"]["reachable_fraction"].get<double>(), 0.9) << j["given"].dump();
  EXPECT_GE(j["best"]["reachable_fraction"].get<double>(), 0.995) << j["best"].dump();
  EXPECT_EQ(j["best"]["xyz_m"].size(), 3u);
  EXPECT_EQ(j["best"]["rpy_deg"].size(), 3u);
  EXPECT_TRUE(j["best"]["collision_checked"].get<bool>());
  EXPECT_TRUE(j["works"].get<bool>());
  EXPECT_EQ(j["table"], "working_table");
  // Per face: the given placement's shares; the failing ones with where they would be worked.
  ASSERT_EQ(j["faces"].size(), 17u);
  long failing = 0, with_nearest = 0;
  for (const auto& f : j["faces"]) {
    EXPECT_EQ(f["points"].get<long>(),
              f["free"].get<long>() + f["colliding"].get<long>() + f["unreachable"].get<long>());
    EXPECT_GE(f["best"]["share"].get<double>(), 0.995) << f.dump();
    if (f["share"].get<double>() < 0.995) {
      ++failing;
      with_nearest += !f["nearest"].is_null();
    }
  }
  EXPECT_GT(failing, 0);
  EXPECT_GT(with_nearest, 0);
  for (const char* name :
       {"layout.yaml", "layout.json", "reach_map.png", "faces.png", "default_corner.yaml"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / name)) << name;
  }
  EXPECT_TRUE(has(readAll(dir / "layout.yaml"), "die:\n  pose: {xyz_m: ["));
  // The applied copy, in another folder than the scenario's: its paths still resolve, and the
  // run polishes every point with nothing colliding and the physics validated.
  const fs::path run = scratch("run"), db = scratch("run.db");
  const Result applied = props("run " + (dir / "default_corner.yaml").string() + " --quiet --db " +
                               db.string() + " --out " + run.string());
  ASSERT_EQ(applied.status, 0) << applied.out;
  const nlohmann::json summary = nlohmann::json::parse(readAll(run / "summary.json"));
  for (const auto& s : summary["stages"]) {
    if (s["name"] == "trajectory") {
      EXPECT_EQ(s["good_path"]["polished"], s["good_path"]["points"]) << s["good_path"].dump();
    }
    if (s["name"] == "collision") {
      EXPECT_EQ(s["colliding_configurations"], 0) << s.dump();
    }
    if (s["name"] == "physics") {
      EXPECT_TRUE(s["validated"].get<bool>()) << s.dump();
    }
  }
}

TEST(LayoutCli, BadInputIsRefusedAndWritesNothing) {
  const fs::path dir = scratch("bad");
  const Result vary = props("layout scenarios/default.yaml --vary table --out " + dir.string());
  EXPECT_EQ(vary.status, 1) << vary.out;
  EXPECT_TRUE(has(vary.out, "--vary: expected die, robot or both, got 'table'")) << vary.out;
  const Result step = props("layout scenarios/default.yaml --yaw-step-deg 0 --out " + dir.string());
  EXPECT_NE(step.status, 0) << step.out;
  const Result missing = props("layout scenarios/nothing.yaml --out " + dir.string());
  EXPECT_EQ(missing.status, 1) << missing.out;
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
