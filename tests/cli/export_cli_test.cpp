// props export and the export stage as a user meets them: a validated run exported in every
// language and proved by reading back; a run that is not validated refused with exit 3 naming
// why, and marked NOT VALIDATED in every file and row when forced; bad input writes nothing.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_harness.h"

namespace {

using namespace props_cli;

fs::path scratch(const std::string& name) {
  return scratchPath("props_export_", name);
}

TEST(ExportCli, TheDefaultRunExportsEveryLanguageProvedByReadingBack) {
  const fs::path dir = scratch("run"), db = scratch("run.db");
  const Result run =
      props("run scenarios/default.yaml --quiet --db " + db.string() + " --out " + dir.string());
  ASSERT_EQ(run.status, 0) << run.out;
  // The export stage (outputs.export: all) wrote a folder per language and a row each.
  const nlohmann::json summary = nlohmann::json::parse(readAll(dir / "summary.json"));
  bool found = false;
  for (const auto& s : summary["stages"]) {
    if (s["name"] != "export") continue;
    found = true;
    EXPECT_EQ(s["status"], "ok") << s.dump();
    ASSERT_EQ(s["languages"].size(), 6u) << s.dump();
    for (const auto& l : s["languages"]) {
      EXPECT_EQ(l["config_mismatches"], 0) << l.dump();
      EXPECT_LE(l["max_pos_err_m"].get<double>(), 1e-6) << l.dump();
      for (const auto& f : l["files"]) EXPECT_TRUE(fs::is_regular_file(dir / f.get<std::string>()));
    }
  }
  EXPECT_TRUE(found) << "no export stage";
  const Result rows = props("db " + db.string() + " export-csv 1 export");
  EXPECT_TRUE(has(rows.out, "rapid")) << rows.out;
  // props export from the run folder: the fields, per language.
  const fs::path out = scratch("out");
  const Result e =
      props("export " + dir.string() + " --lang all --out " + out.string() + " --json");
  ASSERT_EQ(e.status, 0) << e.out;
  const nlohmann::json j = nlohmann::json::parse(e.out);
  EXPECT_TRUE(j["validated"].get<bool>());
  for (const char* lang : {"nachi", "krl", "rapid", "fanuc", "inform", "urscript"}) {
    const auto& l = j["languages"][lang];
    for (const char* key : {"files", "points", "lines", "parts", "max_pos_err_m", "max_rot_err_rad",
                            "max_joint_err_rad", "config_mismatches", "validated"}) {
      EXPECT_TRUE(l.contains(key)) << lang << " " << key;
    }
    EXPECT_LE(l["max_pos_err_m"].get<double>(), 1e-6) << lang;
    EXPECT_LE(l["max_rot_err_rad"].get<double>(), 1e-6) << lang;
    EXPECT_EQ(l["config_mismatches"], 0) << lang;
    EXPECT_GT(l["points"].get<int>(), 1000) << lang;
  }
  // Again into the same folder: refused, nothing changed.
  const Result again = props("export " + dir.string() + " --lang rapid --out " + out.string());
  EXPECT_EQ(again.status, 1) << again.out;
  EXPECT_TRUE(has(again.out, "exists and is not empty")) << again.out;
  // --task from the database names the same trajectory.
  const Result by_task = props("export --task 1 --db " + db.string() + " --lang krl --out " +
                               scratch("by_task").string());
  EXPECT_EQ(by_task.status, 0) << by_task.out;
  // A typo in --lang, and both a folder and --task: usage errors, nothing written.
  const Result typo =
      props("export " + dir.string() + " --lang rapd --out " + scratch("typo").string());
  EXPECT_EQ(typo.status, 1);
  EXPECT_TRUE(has(typo.out, "--lang 'rapd'")) << typo.out;
  EXPECT_FALSE(fs::exists(scratch("typo")));
  // A trajectory that is not the task's is refused.
  const fs::path copy = scratch("copy");
  fs::create_directories(copy);
  fs::copy_file(dir / "summary.json", copy / "summary.json");
  std::string traj = readAll(dir / "trajectory.csv");
  traj.back() = ' ';
  std::ofstream(copy / "trajectory.csv", std::ios::binary) << traj << "\n";
  const Result tampered =
      props("export " + copy.string() + " --lang rapid --out " + scratch("tampered").string());
  EXPECT_EQ(tampered.status, 1) << tampered.out;
  EXPECT_TRUE(has(tampered.out, "not the trajectory of")) << tampered.out;
}

TEST(ExportCli, ARunThatIsNotValidatedIsRefusedUnlessForced) {
  // props simulate checks no collisions: its run is not validated for export.
  const fs::path dir = scratch("sim"), db = scratch("sim.db");
  const Result sim = props("simulate scenarios/default.yaml --quiet --substep-hz 200 --db " +
                           db.string() + " --out " + dir.string());
  ASSERT_TRUE(sim.status == 0 || sim.status == 3) << sim.out;
  const fs::path out = scratch("sim_out");
  const Result refused = props("export " + dir.string() + " --lang rapid --out " + out.string());
  EXPECT_EQ(refused.status, 3) << refused.out;
  EXPECT_TRUE(has(refused.out, "is not validated: its trajectory was not checked for collisions"))
      << refused.out;
  EXPECT_FALSE(fs::exists(out));
  const Result forced =
      props("export " + dir.string() + " --lang rapid,fanuc --force --out " + out.string());
  ASSERT_EQ(forced.status, 0) << forced.out;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (e.is_regular_file()) {
      EXPECT_TRUE(has(readAll(e.path()), "NOT VALIDATED")) << e.path();
    }
  }
  const Result rows = props("db " + db.string() + " export-csv 1 export");
  EXPECT_TRUE(has(rows.out, "rapid")) << rows.out;
  EXPECT_TRUE(has(rows.out, "fanuc")) << rows.out;
  EXPECT_TRUE(has(rows.out, ",0,1,none,")) << rows.out;  // validated 0, forced 1, calibration
}

}  // namespace
