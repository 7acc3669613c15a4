// Scenario files (twin/scenario): values in SI after their unit suffixes, and errors that name
// the file, the line and the key. Messages are pinned: they are part of the interface.

#include "twin/scenario/scenario_loader.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "twin/core/error.h"

namespace props {
namespace {

namespace fs = std::filesystem;
const std::string kSource = PROPS_SOURCE_DIR;
const std::string kData = PROPS_TEST_DATA;

std::string errorOf(const std::string& path) {
  try {
    loadScenario(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// A scenario written to a temporary file; `ROOT` in the text stands for the source tree.
std::string scenarioFile(const std::string& name, std::string text) {
  for (auto at = text.find("ROOT"); at != std::string::npos; at = text.find("ROOT")) {
    text.replace(at, 4, kSource);
  }
  const std::string path =
      (fs::temp_directory_path() / ("props_scenario_" + name + ".yaml")).string();
  std::ofstream(path) << text;
  return path;
}

TEST(Scenario, DefaultLoadsInSiUnits) {
  const Scenario s = loadScenario(kSource + "/scenarios/default.yaml");
  EXPECT_EQ(s.name, "default");
  EXPECT_TRUE(fs::exists(s.cell.robot.urdf_file));
  EXPECT_DOUBLE_EQ(s.process.feed_rate_m_per_s, 0.03);
  EXPECT_DOUBLE_EQ(s.process.step_over_m, 0.005);
  EXPECT_DOUBLE_EQ(s.process.approach_height_m, 0.02);
  EXPECT_EQ(s.process.pattern, "zigzag");
  EXPECT_DOUBLE_EQ(s.cell.tool.tip_radius_m, 0.005);
  EXPECT_EQ(s.process.faces.size(), 17u);
  EXPECT_DOUBLE_EQ(s.process.spacing_m, 0.002);
  EXPECT_DOUBLE_EQ(s.cell.tool.compliance.stroke_m, 0.012);
  EXPECT_DOUBLE_EQ(s.cell.tool.X_TC.translation().z(), 0.18);
  EXPECT_EQ(s.cell.die.unit, LengthUnit::kMillimetre);
  ASSERT_EQ(s.cell.parts.size(), 2u);
  EXPECT_EQ(s.cell.parts[0].shape_P.pieces.size(), 5u);
  EXPECT_EQ(s.cell.parts[1].kind, PartKind::kToolStand);
  EXPECT_EQ(s.cell.tool.body_T.pieces.size(), 3u);
  EXPECT_NEAR(s.process.max_tool_tilt_rad, 30 * M_PI / 180, 1e-15);
  EXPECT_NEAR(s.process.tool_lean_rad, 15 * M_PI / 180, 1e-15);
}

TEST(Scenario, RotationsInDegreesAndRadiansAgree) {
  const std::string robot = "robot: {urdf: ROOT/models/robots/nachi7601/urdf/nachi7601.urdf, ";
  const Scenario deg = loadScenario(scenarioFile("deg", robot + "pose: {rpy_deg: [0, 0, 90]}}\n"));
  const Scenario rad =
      loadScenario(scenarioFile("rad", robot + "pose: {rpy_rad: [0, 0, 1.5707963267948966]}}\n"));
  EXPECT_LT((deg.cell.robot.X_WB.matrix() - rad.cell.robot.X_WB.matrix()).norm(), 1e-15);
}

TEST(Scenario, UnknownKeyIsAnErrorWithFileLineAndKey) {
  EXPECT_EQ(errorOf(kData + "/unknown_key.yaml"),
            kData +
                "/unknown_key.yaml:5:3: unknown key 'process.spindle_speed_rpm' (expected one of: "
                "approach_axis, approach_height_m, approach_height_mm, faces, feed_rate_m_s, "
                "feed_rate_mm_s, "
                "force_target_n, force_tolerance_n, max_tool_tilt_deg, max_tool_tilt_rad, pattern, "
                "spacing_m, spacing_mm, step_over_m, step_over_mm, tool_lean_deg, tool_lean_rad)");
}

TEST(Scenario, WrongTypeSaysWhatWasExpected) {
  EXPECT_EQ(
      errorOf(kData + "/wrong_type.yaml"),
      kData + "/wrong_type.yaml:4:19: key 'process.feed_rate_mm_s': expected a number, got 'fast'");
}

TEST(Scenario, MissingFileNamesTheKey) {
  const std::string e = errorOf(kData + "/missing_file.yaml");
  EXPECT_NE(e.find("missing_file.yaml:2:9: key 'robot.urdf': file not found: "), std::string::npos)
      << e;
}

TEST(Scenario, OneUnitSpellingOnly) {
  const std::string e = errorOf(kData + "/both_units.yaml");
  EXPECT_NE(e.find("keys 'process.step_over_m' and 'process.step_over_mm' both given"),
            std::string::npos)
      << e;
}

TEST(Scenario, MoreBadInput) {
  EXPECT_NE(errorOf(kData + "/nothing_here.yaml").find("no such scenario file"), std::string::npos);
  EXPECT_NE(errorOf(scenarioFile("yaml", "robot: [unclosed\n")).find("malformed YAML"),
            std::string::npos);
  EXPECT_NE(errorOf(scenarioFile("norobot", "name: x\n")).find("missing required key 'robot'"),
            std::string::npos);
  const std::string robot = "robot: {urdf: ROOT/models/robots/nachi7601/urdf/nachi7601.urdf}\n";
  EXPECT_NE(errorOf(scenarioFile("pattern", robot + "process: {pattern: circles}\n"))
                .find("key 'process.pattern': expected one of zigzag, oneway, contour, spiral, got "
                      "'circles'"),
            std::string::npos);
  EXPECT_NE(
      errorOf(
          scenarioFile("box", robot + "parts: [{name: t, shapes: [{box: {size_m: [1, 2]}}]}]\n"))
          .find(
              "key 'parts[0].shapes[0].box.size_m': expected a list of 3 numbers, got a list of 2"),
      std::string::npos);
  EXPECT_NE(
      errorOf(scenarioFile("neg",
                           robot + "parts: [{name: t, shapes: [{box: {size_m: [1, -2, 1]}}]}]\n"))
          .find("box size y must be positive"),
      std::string::npos);
  // Sizes no cell has: a position a kilometre out, a box as long, a tip of a metre.
  EXPECT_NE(
      errorOf(scenarioFile("far", robot + "parts: [{name: t, pose: {xyz_m: [1e300, 0, 0]}, "
                                          "shapes: [{box: {size_m: [1, 1, 1]}}]}]\n"))
          .find("key 'parts[0].pose.xyz_m': a position more than 1 km from the cell's origin"),
      std::string::npos);
  EXPECT_NE(errorOf(scenarioFile("long", robot + "parts: [{name: t, shapes: [{box: {size_m: "
                                                 "[1, 1e9, 1]}}]}]\n"))
                .find("key 'parts[0].shapes[0].box.size_m': a box more than 1 km long"),
            std::string::npos);
  EXPECT_NE(errorOf(scenarioFile("tip", robot + "tool: {tip: {shape: sphere, radius_m: 1000}}\n"))
                .find("expected a positive length of at most 0.5 m"),
            std::string::npos);
  EXPECT_NE(errorOf(scenarioFile("die", robot + "die: {file: ROOT/README.md}\n"))
                .find("expected a CAD file"),
            std::string::npos);
  EXPECT_NE(errorOf(scenarioFile("tilt", robot + "process: {max_tool_tilt_deg: 95}\n"))
                .find("expected angles under 90 degrees"),
            std::string::npos);
}

TEST(Scenario, PlanningSection) {
  const std::string robot = "robot: {urdf: ROOT/models/robots/nachi7601/urdf/nachi7601.urdf}\n";
  const Scenario d = loadScenario(scenarioFile("plan_default", robot));
  EXPECT_TRUE(d.planning.good_path);
  EXPECT_EQ(d.planning.planner, PlannerKind::kRrtConnect);
  const Scenario s = loadScenario(scenarioFile(
      "plan",
      robot + "planning: {good_path: false, planner: bitrrt, time_limit_s: 2.5, seed: 7}\n"));
  EXPECT_FALSE(s.planning.good_path);
  EXPECT_EQ(s.planning.planner, PlannerKind::kBiTrrt);
  EXPECT_DOUBLE_EQ(s.planning.time_limit_s, 2.5);
  EXPECT_EQ(s.planning.seed, 7u);
  EXPECT_NE(errorOf(scenarioFile("plan_typo", robot + "planning: {planer: rrtconnect}\n"))
                .find("unknown key 'planning.planer'"),
            std::string::npos);
  EXPECT_NE(errorOf(scenarioFile("plan_kind", robot + "planning: {planner: rrt}\n"))
                .find("key 'planning.planner': expected one of rrtconnect, bitrrt, lazyprm, prm, "
                      "got 'rrt'"),
            std::string::npos);
  EXPECT_NE(errorOf(scenarioFile("plan_seed", robot + "planning: {seed: -1}\n"))
                .find("key 'planning.seed': expected a whole number"),
            std::string::npos);
  EXPECT_NE(errorOf(scenarioFile("plan_time", robot + "planning: {time_limit_s: 0}\n"))
                .find("key 'planning.time_limit_s': expected a positive number"),
            std::string::npos);
}

}  // namespace
}  // namespace props

namespace props {
namespace {

// Cameras of the scenario's own: SI after their unit suffixes, and names that cannot shadow the
// presets or each other.
TEST(Scenario, CamerasInOutputs) {
  const std::string robot = "robot: {urdf: ROOT/models/robots/nachi7601/urdf/nachi7601.urdf}\n";
  const Scenario s = loadScenario(scenarioFile(
      "cameras", robot + "outputs: {cameras: [{name: close, eye_mm: [1000, -500, 1200], "
                         "target_m: [1.25, 0, 0.8], up: [0, 0, 2], fov_deg: 30}]}\n"));
  ASSERT_EQ(s.outputs.cameras.size(), 1u);
  const CameraEntry& c = s.outputs.cameras[0];
  EXPECT_EQ(c.name, "close");
  EXPECT_TRUE(c.eye_W.isApprox(Vec3(1.0, -0.5, 1.2)));
  EXPECT_TRUE(c.target_W.isApprox(Vec3(1.25, 0.0, 0.8)));
  EXPECT_TRUE(c.up_W.isApprox(Vec3::UnitZ()));
  EXPECT_NEAR(c.fov_y_rad, 30.0 * M_PI / 180.0, 1e-12);
  EXPECT_NE(errorOf(scenarioFile("camera_iso",
                                 robot + "outputs: {cameras: [{name: iso, eye_m: [1, 0, 1], "
                                         "target_m: [0, 0, 0]}]}\n"))
                .find("camera name 'iso' is taken"),
            std::string::npos);
  EXPECT_NE(errorOf(scenarioFile("camera_eye", robot + "outputs: {cameras: [{name: a, "
                                                       "target_m: [0, 0, 0]}]}\n"))
                .find("missing required key 'outputs.cameras[0].eye_m' or "
                      "'outputs.cameras[0].eye_mm'"),
            std::string::npos);
  EXPECT_NE(errorOf(scenarioFile("camera_up", robot + "outputs: {cameras: [{name: a, eye_m: [0, "
                                                      "0, 2], target_m: [0, 0, 0]}]}\n"))
                .find("key 'up' must not be zero or along the line of sight"),
            std::string::npos);
}

TEST(Scenario, NamesThatBecomePathsStayOneSafeComponent) {
  // The scenario's name goes into the run folder's name, a camera's into its image's: absolute
  // names, "..", separators, newlines, NUL, hidden names and 10,000 characters are refused with
  // the file, the line and the key; a name taken from the file's own name is made safe.
  const std::string robot = "robot: {urdf: ROOT/models/robots/nachi7601/urdf/nachi7601.urdf}\n";
  const std::string hostile[] = {"/tmp/evil", "../../etc", "a/b",    "\"a\\nb\"",
                                 "\"a\\0b\"", ".hidden",   "\"..\"", std::string(10000, 'x'),
                                 "\"a b\""};
  int k = 0;
  for (const std::string& name : hostile) {
    const std::string file =
        scenarioFile("hostile_name" + std::to_string(k), robot + "name: " + name + "\n");
    const std::string e = errorOf(file);
    EXPECT_EQ(e.rfind(file + ":2:", 0), 0u) << e;
    EXPECT_NE(e.find("key 'name': expected a name of 1 to 100 letters, digits"), std::string::npos)
        << e;
    const std::string cam = scenarioFile("hostile_camera" + std::to_string(k++),
                                         robot + "outputs: {cameras: [{name: " + name +
                                             ", eye_m: [1, 0, 1], target_m: [0, 0, 0]}]}\n");
    const std::string ec = errorOf(cam);
    EXPECT_NE(ec.find("key 'outputs.cameras[0].name': expected a name of 1 to 100"),
              std::string::npos)
        << ec;
  }
  // The run folder of outputs.dir: relative file names, inside the scenario's folder or the one
  // above it; absolute paths, deeper climbs and the same hostile names are refused.
  const std::string dirs[] = {"/tmp/evil", "../../etc",       "\"a\\nb\"", ".",
                              "..",        "runs/../../../x", "\"a\\0b\"", std::string(10000, 'x')};
  for (const std::string& dir : dirs) {
    const std::string file =
        scenarioFile("hostile_dir" + std::to_string(k++), robot + "outputs: {dir: " + dir + "}\n");
    const std::string e = errorOf(file);
    EXPECT_NE(e.find("key 'outputs.dir': expected a relative path of file names"),
              std::string::npos)
        << dir << ": " << e;
  }
  const Scenario d =
      loadScenario(scenarioFile("fine_dir", robot + "outputs: {dir: ../results/runs/mine}\n"));
  EXPECT_EQ(fs::path(d.outputs.dir),
            (fs::temp_directory_path() / "../results/runs/mine").lexically_normal());
  // Control characters are shown escaped, long names cut.
  EXPECT_NE(errorOf(scenarioFile("hostile_nl", robot + "name: \"a\\nb\"\n")).find("got 'a\\x0ab'"),
            std::string::npos);
  // No name: the file's own name, made safe.
  const Scenario s = loadScenario(scenarioFile("my job (v2)", robot));
  EXPECT_EQ(s.name, "props_scenario_my_job__v2_");
}

// Found by the scenario fuzzer (tests/fuzz/corpus/scenario/list_as_key.yaml): a flow list as a
// key of a mapping made yaml-cpp throw past the loader, which ended the program.
TEST(Scenario, KeysThatAreNotNamesAreErrors) {
  const std::string robot = "robot: {urdf: ROOT/models/robots/nachi7601/urdf/nachi7601.urdf}\n";
  const std::string list_key = scenarioFile(
      "list_key",
      robot + "die: {file: ROOT/models/dies/phone_cover/phone_cover.step, pose: {[1, 2]: 3}}\n");
  const std::string e = errorOf(list_key);
  EXPECT_EQ(e.rfind(list_key + ":2:", 0), 0u) << e;
  EXPECT_NE(e.find("a key must be a name, not a list or a mapping"), std::string::npos) << e;
  const std::string paths =
      scenarioFile("map_path",
                   "robot: {urdf: ROOT/models/robots/nachi7601/urdf/nachi7601.urdf, "
                   "package_paths: [{a: b}]}\n");
  EXPECT_NE(errorOf(paths).find("expected a list of folders"), std::string::npos) << errorOf(paths);
}

// die.unit is honoured when written (over a CAD file's own unit), die.scale is a factor above 0.
TEST(Scenario, DieUnitAndScale) {
  const std::string robot = "robot: {urdf: ROOT/models/robots/nachi7601/urdf/nachi7601.urdf}\n";
  const std::string die = "die: {file: ROOT/models/dies/phone_cover/phone_cover.step";
  const Scenario plain = loadScenario(scenarioFile("die_plain", robot + die + "}\n"));
  EXPECT_FALSE(plain.cell.die.unit_given);
  EXPECT_EQ(plain.cell.die.scale, 1.0);
  const Scenario given =
      loadScenario(scenarioFile("die_given", robot + die + ", unit: in, scale: 2.5}\n"));
  EXPECT_TRUE(given.cell.die.unit_given);
  EXPECT_EQ(given.cell.die.unit, LengthUnit::kInch);
  EXPECT_EQ(given.cell.die.scale, 2.5);
  for (const char* bad : {"0", "-1", "1e9", ".nan"}) {
    const std::string e =
        errorOf(scenarioFile("die_scale", robot + die + ", scale: " + bad + "}\n"));
    EXPECT_NE(e.find("key 'die.scale'"), std::string::npos) << bad << ": " << e;
  }
}

TEST(Scenario, RobotHome) {
  const std::string urdf = "robot: {urdf: ROOT/models/robots/nachi7601/urdf/nachi7601.urdf";
  EXPECT_TRUE(loadScenario(scenarioFile("home_none", urdf + "}\n")).cell.robot.home.empty());
  const Scenario s =
      loadScenario(scenarioFile("home_deg", urdf + ", home_deg: [0, 90, -45, 0, 30, 180]}\n"));
  ASSERT_EQ(s.cell.robot.home.size(), 6u);
  EXPECT_NEAR(s.cell.robot.home[1], M_PI / 2, 1e-15);
  EXPECT_NEAR(s.cell.robot.home[5], M_PI, 1e-15);
  const std::string e =
      errorOf(scenarioFile("home_both", urdf + ", home_deg: [0], home_rad: [0]}\n"));
  EXPECT_NE(e.find("both given"), std::string::npos) << e;
}

TEST(Scenario, ApproachAxisInTheWorldOrTheDie) {
  const std::string urdf = "robot: {urdf: ROOT/models/robots/nachi7601/urdf/nachi7601.urdf}\n";
  const Scenario w = loadScenario(
      scenarioFile("axis_world", urdf + "process: {approach_axis: {world: [0, 0, -2]}}\n"));
  EXPECT_TRUE(w.process.approach_axis_given);
  EXPECT_TRUE(w.process.approach_axis_in_world);
  EXPECT_NEAR(w.process.approach_axis.z(), -1.0, 1e-15);
  const Scenario d = loadScenario(
      scenarioFile("axis_die", urdf + "process: {approach_axis: {die: [0, -1, 0]}}\n"));
  EXPECT_FALSE(d.process.approach_axis_in_world);
  const std::string both = errorOf(scenarioFile(
      "axis_both", urdf + "process: {approach_axis: {die: [0, 0, -1], world: [0, 0, -1]}}\n"));
  EXPECT_NE(both.find("expected one of 'world' or 'die'"), std::string::npos) << both;
  const std::string zero =
      errorOf(scenarioFile("axis_zero", urdf + "process: {approach_axis: {world: [0, 0, 0]}}\n"));
  EXPECT_NE(zero.find("must not be zero"), std::string::npos) << zero;
  const std::string typo =
      errorOf(scenarioFile("axis_typo", urdf + "process: {approach_axis: {wrld: [0, 0, -1]}}\n"));
  EXPECT_NE(typo.find("wrld"), std::string::npos) << typo;
}

TEST(Scenario, PhysicsFaults) {
  // physics.die_error moves the simulated die in its own frame; physics.bump sits at a die-frame
  // point or a polish point; a bump needs one of the two, a height, and sane sizes.
  const std::string robot = "robot: {urdf: ROOT/models/robots/nachi7601/urdf/nachi7601.urdf}\n";
  const Scenario none = loadScenario(scenarioFile("no_faults", robot));
  EXPECT_FALSE(none.physics.die_error);
  EXPECT_FALSE(none.physics.bump);
  const Scenario s = loadScenario(scenarioFile(
      "faults", robot + "physics:\n  die_error: {xyz_mm: [0, 0, 3], rpy_deg: [0, 0, 90]}\n"
                        "  bump: {at_mm: [10, 20, 30], height_mm: -1.5, radius_mm: 8}\n"));
  EXPECT_TRUE(s.physics.die_error);
  EXPECT_LT((s.physics.X_D_Dsim.translation() - Vec3(0, 0, 0.003)).norm(), 1e-15);
  EXPECT_NEAR((s.physics.X_D_Dsim.linear() * Vec3::UnitX()).y(), 1.0, 1e-12);
  EXPECT_TRUE(s.physics.bump);
  EXPECT_LT((s.physics.bump_at_D - Vec3(0.01, 0.02, 0.03)).norm(), 1e-15);
  EXPECT_EQ(s.physics.bump_point, -1);
  EXPECT_DOUBLE_EQ(s.physics.bump_height_m, -0.0015);
  EXPECT_DOUBLE_EQ(s.physics.bump_radius_m, 0.008);
  const Scenario p = loadScenario(
      scenarioFile("bump_point", robot + "physics: {bump: {point: 450, height_mm: 3}}\n"));
  EXPECT_EQ(p.physics.bump_point, 450);
  EXPECT_DOUBLE_EQ(p.physics.bump_radius_m, 0.01);
  const std::pair<const char*, const char*> bad[] = {
      {"physics: {bump: {height_mm: 3}}", "expected one of 'physics.bump.at_m'"},
      {"physics: {bump: {point: 3, at_mm: [0, 0, 0], height_mm: 3}}", "expected one of"},
      {"physics: {bump: {point: 3}}", "missing required key 'physics.bump.height_m'"},
      {"physics: {bump: {point: 3, height_mm: 0}}", "expected a non-zero height"},
      {"physics: {bump: {point: 3, height_mm: 3, radius_mm: -1}}", "expected a radius above 0"},
      {"physics: {bump: {point: -3, height_mm: 3}}", "expected a whole number >= 0"},
      {"physics: {die_error: {xyz_m: [2, 0, 0]}}", "expected an error of at most 1 m"},
      {"physics: {die_eror: {xyz_mm: [0, 0, 1]}}", "physics.die_eror"},
  };
  for (const auto& [text, want] : bad) {
    const std::string e = errorOf(scenarioFile("bad_fault", robot + text + "\n"));
    EXPECT_NE(e.find(want), std::string::npos) << text << ": " << e;
  }
}

TEST(Scenario, DuplicateKeysHugeFaceIndicesAndAbsurdFeedsAreErrors) {
  // YAML keeps one of two equal keys without a word; a face index of 1e20 wraps when made an int;
  // a feed of 1e9 mm/s is a unit slip: each is refused, naming the file, line and key.
  const std::string robot = "robot: {urdf: ROOT/models/robots/nachi7601/urdf/nachi7601.urdf}\n";
  const std::string dup = scenarioFile("dup_key", robot + "name: a\nname: b\n");
  EXPECT_EQ(errorOf(dup), dup + ":3:1: duplicate key 'name' (first at line 2)");
  const std::string nested =
      scenarioFile("dup_nested", robot + "process: {pattern: zigzag, pattern: spiral}\n");
  EXPECT_NE(errorOf(nested).find("duplicate key 'process.pattern' (first at line 2)"),
            std::string::npos)
      << errorOf(nested);
  const std::string faces = scenarioFile("huge_face", robot + "process: {faces: [1e20]}\n");
  EXPECT_NE(errorOf(faces).find("key 'process.faces': expected face indices (0, 1, ...) below "
                                "1,000,000"),
            std::string::npos)
      << errorOf(faces);
  const std::string feed = scenarioFile("huge_feed", robot + "process: {feed_rate_mm_s: 1e9}\n");
  EXPECT_NE(errorOf(feed).find("expected a feed rate up to 10 m/s"), std::string::npos)
      << errorOf(feed);
}

}  // namespace
}  // namespace props
