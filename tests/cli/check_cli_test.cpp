// props check and props replay as a user runs them: a baseline written and held, a worse run
// (a stiffer spring) caught as a regression naming the metrics that moved, a run made again
// with the same metrics, and a changed die file named instead of used.

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_harness.h"
#include "twin/png/png_reader.h"

namespace props_cli {
namespace {

fs::path scratch(const std::string& name) {
  return scratchPath("props_check_cli_", name);
}

// The default scenario cut down to the pocket's floor at a wide step-over (a few seconds a run),
// with its paths absolute and its die a copy in `dir` (so that the test can change it).
fs::path smallScenario(const fs::path& dir, const std::string& name, int stiffness) {
  fs::create_directories(dir);
  const fs::path die = dir / "phone_cover.step";
  if (!fs::exists(die)) fs::copy_file(kSource + "/models/dies/phone_cover/phone_cover.step", die);
  std::string s = readAll(kSource + "/scenarios/default.yaml");
  auto replace = [&](const std::string& a, const std::string& b) {
    const auto at = s.find(a);
    EXPECT_NE(at, std::string::npos) << a;
    if (at != std::string::npos) s.replace(at, a.size(), b);
  };
  replace("name: default", "name: " + name);
  replace("../models/robots", kSource + "/models/robots");
  replace("../models/dies/phone_cover/phone_cover.step", die.string());
  replace("faces: [6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22]", "faces: [22]");
  replace("step_over_mm: 5", "step_over_mm: 25");
  replace("stiffness_n_per_m: 2000", "stiffness_n_per_m: " + std::to_string(stiffness));
  const fs::path file = dir / (name + ".yaml");
  std::ofstream(file) << s;
  return file;
}

TEST(CheckCli, BaselineHoldsAndAStifferSpringIsARegression) {
  const fs::path dir = scratch("check");
  const fs::path scenario = smallScenario(dir, "small", 2000);
  const std::string db = " --db " + (dir / "props.db").string();
  const fs::path baseline = dir / "baselines" / "small.json";

  const Result none = props("check " + scenario.string() + db);
  EXPECT_EQ(none.status, 1) << none.out;
  EXPECT_TRUE(has(none.out, baseline.string() + ": no baseline for scenario 'small'")) << none.out;

  const Result update =
      props("check " + scenario.string() + " --update --out " + (dir / "r1").string() + db);
  ASSERT_EQ(update.status, 0) << update.out;
  ASSERT_TRUE(fs::exists(baseline));
  const nlohmann::json b = nlohmann::json::parse(readAll(baseline));
  EXPECT_EQ(b["scenario"], "small");
  EXPECT_TRUE(b["metrics"]["trajectory.sha256"]["exact"].get<bool>());
  EXPECT_EQ(b["metrics"]["trajectory.sha256"]["value"], sha256sum(dir / "r1" / "trajectory.csv"));
  EXPECT_FALSE(b["metrics"]["contact.force_rms_err_n"]["exact"].get<bool>());
  // The smallest clearance along the program: found, and the pair that comes that near named.
  const double clearance = b["metrics"]["collision.smallest_clearance_m"]["value"].get<double>();
  EXPECT_GE(clearance, 0.0);
  EXPECT_LE(clearance, 0.05);
  const nlohmann::json collisions = nlohmann::json::parse(readAll(dir / "r1" / "collisions.json"));
  EXPECT_EQ(collisions["smallest_clearance_m"].get<double>(), clearance);
  if (clearance < 0.05) {
    EXPECT_FALSE(collisions["smallest_clearance_pair"].get<std::string>().empty());
    EXPECT_GE(collisions["smallest_clearance_knot"].get<long>(), 0);
  }
  // The run folder's own metrics are the same file as the baseline, value for value.
  const nlohmann::json own = nlohmann::json::parse(readAll(dir / "r1" / "metrics.json"));
  EXPECT_EQ(own["metrics"], b["metrics"]);

  const Result same =
      props("check " + scenario.string() + " --json --out " + (dir / "r2").string() + db);
  ASSERT_EQ(same.status, 0) << same.out;
  const nlohmann::json j = nlohmann::json::parse(same.out);
  EXPECT_FALSE(j["regression"].get<bool>());
  EXPECT_EQ(j["regressed"], 0);
  EXPECT_EQ(j["missing"], 0);

  // Three times as stiff: pressed less deep (a new trajectory, a regression), while the force
  // holds its target (the press depth follows the stiffness; the contact is the exact surface's).
  const fs::path stiff = smallScenario(dir, "stiff", 6000);
  const Result worse = props("check " + stiff.string() + " --baseline " + baseline.string() +
                             " --out " + (dir / "r3").string() + db);
  EXPECT_EQ(worse.status, 4) << worse.out;
  for (const char* m : {"trajectory.sha256", "trajectory.knots", "regressed"}) {
    EXPECT_TRUE(has(worse.out, m)) << m << "\n" << worse.out;
  }
  EXPECT_FALSE(has(worse.out, "contact.force_mean_n")) << worse.out;
  EXPECT_FALSE(has(worse.out, "collision.colliding_moves")) << worse.out;  // holds: not listed

  // The tolerances and directions the baseline states are the ones used: a baseline whose RMS
  // error was 1 N worse is improved on; a mean force 1 N off holds within 2 N, not within 0.05.
  nlohmann::json edited = b;
  auto& metrics = edited["metrics"];
  metrics["contact.force_rms_err_n"]["value"] =
      metrics["contact.force_rms_err_n"]["value"].get<double>() + 1.0;
  metrics["contact.force_mean_n"]["value"] =
      metrics["contact.force_mean_n"]["value"].get<double>() + 1.0;
  metrics["contact.force_mean_n"]["abs_tol"] = 2.0;
  const fs::path edited_file = dir / "edited.json";
  std::ofstream(edited_file) << edited.dump(2);
  const Result better = props("check " + scenario.string() + " --baseline " + edited_file.string() +
                              " --out " + (dir / "r4").string() + db);
  EXPECT_EQ(better.status, 0) << better.out;
  EXPECT_TRUE(has(better.out, "1 improved")) << better.out;
  metrics["contact.force_mean_n"]["abs_tol"] = 0.05;
  std::ofstream(edited_file) << edited.dump(2);
  const Result off = props("check " + scenario.string() + " --baseline " + edited_file.string() +
                           " --out " + (dir / "r5").string() + db);
  EXPECT_EQ(off.status, 4) << off.out;
  EXPECT_TRUE(has(off.out, "contact.force_mean_n")) << off.out;
}

// report.html in a real headless browser (Debian's chromium): the page loads from the folder
// alone (no network), every image and plot in it is there and decodes, and its screenshot is not
// blank. `props plot` draws the same plots from the run folder's files.
TEST(CheckCli, TheReportOpensInABrowserWithEveryImage) {
  const fs::path dir = scratch("report");
  const fs::path scenario = smallScenario(dir, "small", 2000);
  const Result run = props("run " + scenario.string() + " --out " + (dir / "r").string() +
                           " --db " + (dir / "props.db").string());
  ASSERT_EQ(run.status, 0) << run.out;
  const std::string page = readAll(dir / "r" / "report.html");
  for (const char* part : {"<h2>Stages</h2>", "<h2>Program</h2>", "<h2>The cell</h2>",
                           "<h2>Polish points</h2>", "<h2>Contact force</h2>", "<h2>Tracking</h2>",
                           "report/marks.png", "report/force_path0.png", "report/tracking.png"}) {
    EXPECT_TRUE(has(page, part)) << part;
  }
  EXPECT_FALSE(has(page, "http://") || has(page, "https://") || has(page, "<script"));
  for (const char* what : {"force", "tracking", "marks"}) {
    const fs::path out = dir / (std::string(what) + ".png");
    const Result plot =
        props("plot " + (dir / "r").string() + " --what " + what + " --out " + out.string());
    EXPECT_EQ(plot.status, 0) << plot.out;
    EXPECT_GT(props::readPng(out.string()).width, 0);
  }
  EXPECT_EQ(props("plot " + (dir / "r").string() + " --what speed --out x.png").status, 1);

  if (shell("command -v chromium > /dev/null").status != 0) {
    GTEST_SKIP() << "chromium is not installed (scripts/setup-debian.sh installs it)";
  }
  // A page beside the report that loads it in a frame and lists the images that did not load.
  std::ofstream(dir / "r" / "check.html")
      << "<!DOCTYPE html><html><body><pre id=\"out\">NOT RUN</pre>"
         "<iframe id=\"f\" src=\"report.html\" width=\"1200\" height=\"800\"></iframe><script>"
         "document.getElementById('f').addEventListener('load', function () {"
         "var imgs = Array.prototype.slice.call(this.contentDocument.images);"
         "var bad = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); });"
         "document.getElementById('out').textContent = 'LOADED ' + imgs.length + ' BROKEN ' + "
         "bad.length + ' ' + bad.map(function (i) { return i.getAttribute('src'); }).join(' ');"
         "});</script></body></html>";
  const std::string chromium =
      "chromium --headless=new --no-sandbox --disable-gpu --allow-file-access-from-files "
      "--virtual-time-budget=10000 ";
  const Result dom =
      shell(chromium + "--dump-dom file://" + (dir / "r" / "check.html").string() + " 2>/dev/null");
  ASSERT_TRUE(has(dom.out, "LOADED ")) << dom.out;
  EXPECT_TRUE(has(dom.out, " BROKEN 0 ")) << dom.out.substr(dom.out.find("LOADED"), 300);
  const std::size_t images = std::stoul(dom.out.substr(dom.out.find("LOADED ") + 7));
  EXPECT_GE(images, 3u);
  const fs::path shot = dir / "shot.png";
  const Result screenshot =
      shell(chromium + "--hide-scrollbars --window-size=1280,2400 --screenshot=" + shot.string() +
            " file://" + (dir / "r" / "report.html").string() + " 2>&1");
  ASSERT_TRUE(fs::exists(shot)) << screenshot.out;
  const props::RgbImage img = props::readPng(shot.string());
  std::size_t inked = 0;
  for (std::size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
    inked += img.rgb[i] < 200 || img.rgb[i + 1] < 200 || img.rgb[i + 2] < 200;
  }
  EXPECT_GT(inked, img.rgb.size() / 3 / 50) << "the screenshot is (nearly) blank";
}

TEST(CheckCli, ReplayGivesTheSameMetricsAndNamesAChangedDie) {
  const fs::path dir = scratch("replay");
  const fs::path scenario = smallScenario(dir, "small", 2000);
  const std::string db = " --db " + (dir / "props.db").string();
  const Result run = props("run " + scenario.string() + " --out " + (dir / "r1").string() + db);
  ASSERT_EQ(run.status, 0) << run.out;
  for (const char* f : {"inputs.json", "metrics.json", "scenario.yaml"}) {
    EXPECT_TRUE(fs::exists(dir / "r1" / f)) << f;
  }
  EXPECT_EQ(readAll(dir / "r1" / "scenario.yaml"), readAll(scenario));
  const nlohmann::json inputs = nlohmann::json::parse(readAll(dir / "r1" / "inputs.json"));
  std::set<std::string> roles;
  for (const auto& f : inputs["files"]) {
    roles.insert(f["role"].get<std::string>());
    EXPECT_EQ(f["sha256"], sha256sum(f["file"].get<std::string>())) << f;
  }
  EXPECT_EQ(roles, (std::set<std::string>{"scenario", "urdf", "mesh", "die"}));

  const Result replay =
      props("replay " + (dir / "r1").string() + " --json --out " + (dir / "r2").string() + db);
  ASSERT_EQ(replay.status, 0) << replay.out;
  const nlohmann::json j = nlohmann::json::parse(replay.out);
  EXPECT_TRUE(j["same"].get<bool>()) << replay.out;
  EXPECT_EQ(sha256sum(dir / "r1" / "trajectory.csv"), sha256sum(dir / "r2" / "trajectory.csv"));

  // The die changed since: named, and nothing run.
  std::ofstream(dir / "phone_cover.step", std::ios::app) << "\n";
  const Result changed =
      props("replay " + (dir / "r1").string() + " --out " + (dir / "r3").string() + db);
  EXPECT_EQ(changed.status, 1) << changed.out;
  EXPECT_TRUE(has(changed.out, (dir / "phone_cover.step").string() + " (die): changed, sha256 was"))
      << changed.out;
  EXPECT_FALSE(fs::exists(dir / "r3"));
  EXPECT_EQ(props("replay " + dir.string() + db).status, 1);  // not a run folder
}

TEST(FaultCli, ADieThreeMillimetresHighFailsTheGateAndNamesItsPasses) {
  // physics.die_error moves the simulated die, not the plan: 3 mm into the tool is 6 N at
  // 2,000 N/m, past the 5 N tolerance, so the run fails validation (exit 3) with its passes named
  // and the fault recorded in run.json; a bump at a polish point that does not exist is an error
  // naming the key (exit 1).
  const fs::path dir = scratch("fault");
  const fs::path base = smallScenario(dir, "fault", 2000);
  std::string text = readAll(base);
  std::ofstream(dir / "high.yaml") << text << "\nphysics:\n  die_error: {xyz_mm: [0, 0, 3]}\n";
  const Result high = props("simulate " + (dir / "high.yaml").string() + " --quiet --out " +
                            (dir / "r_high").string() + " --db " + (dir / "props.db").string());
  EXPECT_EQ(high.status, 3) << high.out;
  EXPECT_TRUE(has(high.out, "presses harder than the process asks")) << high.out;
  const nlohmann::json run = nlohmann::json::parse(readAll(dir / "r_high" / "run.json"));
  EXPECT_FALSE(run["validated"].get<bool>());
  EXPECT_NEAR(run["faults"]["die_error"]["xyz_m"][2].get<double>(), 0.003, 1e-12);
  ASSERT_FALSE(run["failed_segments"].empty());
  EXPECT_EQ(run["failed_segments"][0]["reason"], "above band");
  EXPECT_GT(run["largest_pass_mean_err_n"].get<double>(), 5.0);
  EXPECT_EQ(run["contact_model"], "exact surface");

  std::ofstream(dir / "nowhere.yaml")
      << text << "\nphysics:\n  bump: {point: 999999, height_mm: 1}\n";
  const Result nowhere =
      props("simulate " + (dir / "nowhere.yaml").string() + " --quiet --out " +
            (dir / "r_nowhere").string() + " --db " + (dir / "props.db").string());
  EXPECT_EQ(nowhere.status, 1) << nowhere.out;
  EXPECT_TRUE(has(nowhere.out, "key 'physics.bump.point': the tool paths have")) << nowhere.out;
}

}  // namespace
}  // namespace props_cli
