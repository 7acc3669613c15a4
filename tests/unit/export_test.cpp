// Robot programs (twin/export): each language's writer read back by its reader gives the good
// path's poses within 1e-6 m and 1e-6 rad, its joints within 1e-6 rad and its configuration
// flags; long programs split within each controller's limits; hostile names stay harmless; real
// programs written by others are read without failing; a small program's files are golden.
#include "twin/export/export.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "twin/core/error.h"
#include "twin/core/file_name.h"
#include "twin/core/ik.h"
#include "twin/export/export_support.h"
#include "twin/urdf/urdf_loader.h"

namespace props {
namespace {

namespace fs = std::filesystem;

const std::string kRobots = std::string(PROPS_SOURCE_DIR) + "/models/robots/";
const std::string kNachi = kRobots + "nachi7601/urdf/nachi7601.urdf";

// The language of that name in the table (the test fails for a name it lacks).
Language language(const std::string& name) {
  Language l = nullptr;
  EXPECT_TRUE(languageFrom(name, l)) << name;
  return l;
}

bool named(Language l, const char* name) {
  return std::string(toString(l)) == name;
}
const std::string kIrb = kRobots + "ros-industrial_abb/abb_irb2400_support/urdf/irb2400.urdf";
const std::string kKr6 =
    kRobots + "ros-industrial_kuka_experimental/kuka_kr6_support/urdf/kr6r900sixx.urdf";

// A configuration within the limits, its wrist and elbow clear of their singularities (where a
// pose does not fix the joints, no controller's decoding can give them back).
// half_turn: every joint within +-170 degrees too.
Eigen::VectorXd clearConfiguration(const KinematicChain& chain, std::mt19937_64& rng,
                                   bool half_turn = false) {
  for (;;) {
    Eigen::VectorXd q = randomConfiguration(chain, rng, 0.05);
    if (half_turn && q.cwiseAbs().maxCoeff() > 2.96) continue;
    if (std::abs(std::sin(q[4])) > 0.1) return q;
  }
}

// A trajectory: a joint move to q0, then `n` linear steps of up to `step` rad a joint.
Trajectory walk(const KinematicChain& chain, const Eigen::VectorXd& q0, int n, double step,
                std::mt19937_64& rng) {
  Trajectory t;
  t.ok = true;
  TrajectoryKnot k;
  k.q = q0;
  k.kind = MoveKind::kLink;
  k.eased = true;
  t.knots.push_back(k);
  std::uniform_real_distribution<double> u(-step, step);
  for (int i = 0; i < n; ++i) {
    TrajectoryKnot next = t.knots.back();
    for (int j = 0; j < chain.dof(); ++j) {
      const JointLimits& l = chain.joints[j].limits;
      next.q[j] = std::clamp(next.q[j] + u(rng), l.lower + 0.01, l.upper - 0.01);
    }
    if (std::abs(std::sin(next.q[4])) < 0.05) next.q[4] = t.knots.back().q[4];
    next.t_s += 0.05;
    next.eased = false;
    next.kind = i == 0 ? MoveKind::kApproach : i + 1 == n ? MoveKind::kRetract : MoveKind::kPolish;
    next.path = 0;
    t.knots.push_back(next);
  }
  return t;
}

void expectRoundTrip(Language lang, const RobotProgram& p, const KinematicChain& chain,
                     const ExportSettings& settings = {}) {
  const ExportedProgram out = writeProgram(lang, p, settings);
  const ReadProgram read = readProgram(lang, out.files);
  const ExportCheck c = verifyExport(lang, p, read, chain, settings);
  std::string problems;
  for (const auto& s : c.problems) problems += s + "\n";
  EXPECT_TRUE(c.ok()) << toString(lang) << ": pos " << c.max_pos_err_m << " m, rot "
                      << c.max_rot_err_rad << " rad, joints " << c.max_joint_err_rad
                      << " rad, config mismatches " << c.config_mismatches << "\n"
                      << problems;
  EXPECT_EQ(c.points, p.moves.size()) << toString(lang);
  EXPECT_EQ(read.skipped, 0) << toString(lang) << ": "
                             << (read.skipped_examples.empty() ? "" : read.skipped_examples[0]);
  EXPECT_EQ(read.tool_on, 1) << toString(lang);
  EXPECT_EQ(read.tool_off, 1) << toString(lang);
}

TEST(Export, EveryLanguageReadsBackTheGoodPath) {
  for (const std::string& file : {kNachi, kIrb, kKr6}) {
    const RobotModel robot = loadUrdfRobot(file);
    std::mt19937_64 rng(3);
    const Trajectory t = walk(robot.chain, clearConfiguration(robot.chain, rng), 200, 0.01, rng);
    const Iso3 X_WB = poseFromXyzRpy(Vec3(0.1, -0.2, 0.3), Vec3(0, 0, 0.4));
    const Iso3 X_WD = poseFromXyzRpy(Vec3(1.0, 0.2, 0.5), Vec3(0.1, -0.2, 2.0));
    const Iso3 X_FT = poseFromXyzRpy(Vec3(0, 0, 0.05), Vec3(0, 0, 0.3));
    const Iso3 X_TC = poseFromXyzRpy(Vec3(0.01, 0, 0.15), Vec3(0, 0, 0));
    RobotProgram p = buildRobotProgram(t, robot.chain, X_WB, X_WD, X_FT, X_TC, {3}, {});
    p.name = "walk";
    p.robot = robot.name;
    for (Language lang : allLanguages()) {
      SCOPED_TRACE(file);
      expectRoundTrip(lang, p, robot.chain);
    }
  }
}

// A hold at a singular wrist (q5 = 0, the mid-range home of the KR 6) in a turned work object:
// a Cartesian target there, written to 6 decimals, reads back onto other joints (q4 and q6 are
// not fixed by the pose); a hold is a joint move, so every language gives the joints back.
TEST(Export, AHoldAtASingularWristIsAJointMove) {
  const RobotModel robot = loadUrdfRobot(kKr6);
  Eigen::VectorXd home(6);
  home << 0.0, -1.265363707695889, 0.3141592653589793, 0.0, 0.0, 0.0;
  std::mt19937_64 rng(5);
  // Home, the dwell there, then an eased joint move to a walk clear of the singularity.
  Trajectory t = walk(robot.chain, clearConfiguration(robot.chain, rng), 20, 0.01, rng);
  for (TrajectoryKnot& k : t.knots) k.t_s += 1.0;
  TrajectoryKnot start = t.knots.front();
  start.q = home;
  start.t_s = 0.0;
  TrajectoryKnot hold = start;
  hold.eased = false;
  hold.t_s = 0.05;
  t.knots.insert(t.knots.begin(), {start, hold});
  const Iso3 X_WD = poseFromXyzRpy(Vec3(0.72, 0.06, 0.3), Vec3(0, 0, -0.0838));
  RobotProgram p = buildRobotProgram(t, robot.chain, Iso3::Identity(), X_WD, Iso3::Identity(),
                                     poseFromXyzRpy(Vec3(0, 0, 0.18), Vec3(0, 0, 0)), {6}, {});
  p.name = "hold";
  p.robot = robot.name;
  ASSERT_GE(p.moves.size(), 4u);
  EXPECT_TRUE(p.moves[0].joint);
  EXPECT_TRUE(p.moves[1].joint);  // the hold
  EXPECT_TRUE(p.moves[2].joint);  // the eased move to the walk
  EXPECT_FALSE(p.moves[3].joint);
  for (Language lang : allLanguages()) expectRoundTrip(lang, p, robot.chain);
}

// The rotation of a special kind: 180 degrees about a random axis (within 0.1 degree), pitch
// at +-90 degrees (within 1e-9 rad or 0.1 degree), or roll/yaw at the +-180 wrap.
Mat3 specialRotation(int kind, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double small = 0.1 * exporting::kDeg;
  const Vec3 axis = Vec3(u(rng), u(rng), u(rng)).normalized();
  switch (kind % 4) {
    case 0:
      return rotationAbout(axis, exporting::kPi + small * u(rng));
    case 1: {
      const double eps = (kind / 4) % 2 ? 1e-9 * u(rng) : small * u(rng);
      return exporting::rotationFromZyx(
          3.0 * u(rng), (u(rng) > 0 ? 1 : -1) * exporting::kPi / 2 + eps, 3.0 * u(rng));
    }
    case 2:
      return exporting::rotationFromZyx(
          exporting::kPi - small * std::abs(u(rng)) * (u(rng) > 0 ? 1 : -1), 0.5 * u(rng),
          exporting::kPi + small * u(rng));
    default:
      return rotationAbout(axis, exporting::kPi * u(rng));
  }
}

TEST(Export, TenThousandPosesAtTheAwkwardRotations) {
  // 100 programs of 100 points each; each program's work object turned so that its points'
  // orientations in it lie at one kind of awkward rotation (the 180-degree turn of a tool
  // pointing down, pitch +-90 degrees, the roll/yaw wrap), within a fraction of a degree.
  for (const std::string& file : {kNachi, kIrb}) {
    const RobotModel robot = loadUrdfRobot(file);
    std::mt19937_64 rng(11);
    std::size_t points = 0;
    for (int k = 0; k < 50; ++k) {
      // Odd programs keep every joint within +-170 degrees, where every language's flags name
      // the turn of each joint (KRL's T, a sign, and INFORM's RCONF, |q| >= 180, do not on an
      // axis of more than 360 degrees such as the IRB 2400's sixth, +-400: there the decoding
      // goes on from the joints before, as those controllers do).
      const bool half_turn = k % 2 == 1;
      const Trajectory t =
          walk(robot.chain, clearConfiguration(robot.chain, rng, half_turn), 99, 1e-4, rng);
      const Iso3 X_FT = Iso3::Identity();
      const Iso3 X_TC = poseFromXyzRpy(Vec3(0, 0, 0.12), Vec3(0, 0, 0));
      const Iso3 X_BC0 = forwardKinematics(robot.chain, t.knots[0].q) * X_FT * X_TC;
      Iso3 X_UC0 = Iso3::Identity();
      X_UC0.linear() = specialRotation(k, rng);
      X_UC0.translation() = Vec3(0.3, -0.2, 0.1);
      const Iso3 X_WD = X_BC0 * X_UC0.inverse();  // robot base = world
      RobotProgram p =
          buildRobotProgram(t, robot.chain, Iso3::Identity(), X_WD, X_FT, X_TC, {}, {});
      p.name = "awkward";
      for (Language lang : allLanguages()) {
        SCOPED_TRACE(std::to_string(k));
        expectRoundTrip(lang, p, robot.chain);
        // URScript has no flags: the nearest solution only. On the Nachi's offset wrist a
        // pose has up to 16 solutions, two of them on one branch of the eight the flags name:
        // there too the decoding goes on from the joints before.
        if (named(lang, "urscript") || !half_turn || file == kNachi) continue;
        // And from each pose and its flags alone, as a controller decodes a target it jumps to.
        const ExportedProgram out = writeProgram(lang, p);
        const ExportCheck c =
            verifyExport(lang, p, readProgram(lang, out.files), robot.chain, {}, {true});
        EXPECT_TRUE(c.ok()) << toString(lang) << " (flags only): joints " << c.max_joint_err_rad
                            << " rad, " << c.config_mismatches << " mismatches; "
                            << (c.problems.empty() ? "" : c.problems.front());
      }
      points += p.moves.size();
    }
    EXPECT_GE(points, 5000u);
  }
}

TEST(Export, LongProgramsSplitWithinEachLimitAndCallEveryPartInOrder) {
  const RobotModel robot = loadUrdfRobot(kNachi);
  std::mt19937_64 rng(5);
  const Trajectory t = walk(robot.chain, clearConfiguration(robot.chain, rng), 99999, 1e-3, rng);
  RobotProgram p =
      buildRobotProgram(t, robot.chain, Iso3::Identity(), Iso3::Identity(), Iso3::Identity(),
                        poseFromXyzRpy(Vec3(0, 0, 0.1), Vec3::Zero()), {}, {});
  p.name = "long";
  ASSERT_EQ(p.moves.size(), 100000u);
  for (Language lang : allLanguages()) {
    SCOPED_TRACE(toString(lang));
    const LanguageLimits& lim = limitsOf(lang);
    const ExportedProgram out = writeProgram(lang, p);
    EXPECT_GT(out.parts, 1u);
    std::size_t largest = 0, most_lines = 0;
    for (const ExportFile& f : out.files) {
      largest = std::max(largest, f.text.size());
      most_lines =
          std::max(most_lines, std::size_t(std::count(f.text.begin(), f.text.end(), '\n')));
    }
    std::cout << "  " << toString(lang) << ": " << out.parts << " parts, " << out.files.size()
              << " files, at most " << most_lines << " lines and " << largest << " bytes a file"
              << (out.warnings.empty() ? "" : "; " + out.warnings.front()) << "\n";
    for (const ExportFile& f : out.files) {
      EXPECT_TRUE(isSafeFileName(f.name)) << f.name;
      EXPECT_LE(std::count(f.text.begin(), f.text.end(), '\n'), std::ptrdiff_t(lim.max_lines));
      EXPECT_LE(f.text.size(), lim.max_file_bytes) << f.name;
    }
    const ReadProgram read = readProgram(lang, out.files);
    ASSERT_EQ(read.calls.size(), out.parts);
    // Every part once, in order: the numbers the part names end in count up from 1 (Nachi's
    // calls are program numbers, from 2).
    for (std::size_t k = 0; k < read.calls.size(); ++k) {
      const std::string& c = read.calls[k];
      const std::size_t digits = c.find_last_not_of("0123456789") + 1;
      ASSERT_LT(digits, c.size()) << c;
      EXPECT_EQ(std::stoul(c.substr(digits)), k + (named(lang, "nachi") ? 2 : 1)) << c;
    }
    ASSERT_EQ(read.moves.size(), p.moves.size());
    // In order: every 997th move's joints (joint targets) or position (Cartesian ones).
    for (std::size_t i = 0; i < p.moves.size(); i += 997) {
      const ReadMove& m = read.moves[i];
      if (m.joint_target) {
        EXPECT_LT((m.q - p.moves[i].q).norm(), 1e-4);
      } else {
        const Vec3 x = (m.in_wobj ? p.X_BU * m.X_RC : m.X_RC).translation();
        EXPECT_LT((x - p.moves[i].X_BC.translation()).norm(), 1e-6) << i;
      }
    }
    // Positions per part within the limit.
    std::map<std::string, std::size_t> moves_in;
    for (const ReadMove& m : read.moves) ++moves_in[m.file];
    if (!named(lang, "urscript")) {
      for (const auto& [file, n] : moves_in) EXPECT_LE(n, lim.max_positions) << file;
    } else {  // one file, a function a part
      std::istringstream text(out.files.front().text);
      std::size_t n = 0;
      for (std::string line; std::getline(text, line);) {
        if (line.find("def part_") != std::string::npos) n = 0;
        if (line.find("movel(") != std::string::npos || line.find("movej(") != std::string::npos) {
          EXPECT_LE(++n, lim.max_positions);
        }
      }
    }
  }
}

TEST(Export, HostileNamesMakeValidPrograms) {
  const RobotModel robot = loadUrdfRobot(kIrb);
  std::mt19937_64 rng(9);
  const Trajectory t = walk(robot.chain, clearConfiguration(robot.chain, rng), 20, 0.01, rng);
  RobotProgram p = buildRobotProgram(t, robot.chain, Iso3::Identity(), Iso3::Identity(),
                                     Iso3::Identity(), Iso3::Identity(), {}, {});
  std::string hostile = "9 \"die\"; DROP TABLE task;\n'END\r\n}{[]!#\\ \xc3\xbc\xe2\x82\xac /../";
  while (hostile.size() < 200) hostile += "x;\"'\n";
  p.name = hostile;
  p.robot = hostile;
  p.header = hostile + "\n" + hostile;
  p.steps.insert(p.steps.begin() + 1, {ProgramStep::Type::kComment, -1, hostile});
  for (Language lang : allLanguages()) {
    SCOPED_TRACE(toString(lang));
    const ExportedProgram out = writeProgram(lang, p);
    EXPECT_LE(out.program_name.size(), limitsOf(lang).max_name_chars);
    for (const ExportFile& f : out.files) {
      EXPECT_TRUE(isSafeFileName(f.name)) << f.name;
      for (unsigned char c : f.text) EXPECT_TRUE(c == '\n' || c == '\t' || (c >= 32 && c < 127));
    }
    expectRoundTrip(lang, p, robot.chain);
  }
}

// The programs others wrote (tests/data/programs, from ../shared/data/programs with their
// licenses): each reader parses the motion instructions it knows and skips the rest.
TEST(Export, ReservedWordsAreNotProgramNames) {
  const RobotModel robot = loadUrdfRobot(kIrb);
  std::mt19937_64 rng(2);
  const Trajectory t = walk(robot.chain, clearConfiguration(robot.chain, rng), 5, 0.01, rng);
  RobotProgram p = buildRobotProgram(t, robot.chain, Iso3::Identity(), Iso3::Identity(),
                                     Iso3::Identity(), Iso3::Identity(), {}, {});
  for (const char* name : {"default", "END", "def", "Module", "main"}) {
    p.name = name;
    p.robot = name;
    for (Language lang : allLanguages()) {
      const ExportedProgram out = writeProgram(lang, p);
      EXPECT_NE(exporting::upper(out.program_name), exporting::upper(name)) << toString(lang);
      expectRoundTrip(lang, p, robot.chain);
    }
  }
}

TEST(Export, ReadersTakeProgramsWrittenByOthers) {
  const fs::path root = fs::path(PROPS_TEST_DATA) / "programs";
  const std::vector<std::pair<Language, std::string>> dirs = {{language("rapid"), "abb_rapid"},
                                                              {language("fanuc"), "fanuc_ls"},
                                                              {language("krl"), "kuka_krl"},
                                                              {language("urscript"), "urscript"},
                                                              {language("inform"), "yaskawa_jbi"}};
  std::size_t files = 0, moves = 0;
  for (const auto& [lang, dir] : dirs) {
    for (const auto& e : fs::recursive_directory_iterator(root / dir)) {
      const std::string ext = exporting::upper(e.path().extension().string());
      if (ext != ".MOD" && ext != ".SYS" && ext != ".LS" && ext != ".SRC" && ext != ".DAT" &&
          ext != ".URSCRIPT" && ext != ".JBI") {
        continue;
      }
      std::ifstream in(e.path());
      std::stringstream ss;
      ss << in.rdbuf();
      ReadProgram read;
      EXPECT_NO_THROW(read = readProgram(lang, {{e.path().filename().string(), ss.str()}}, true))
          << e.path();
      ++files;
      moves += read.moves.size();
      std::cout << "  " << toString(lang) << " " << e.path().filename().string() << ": "
                << read.moves.size() << " moves, " << read.skipped << " lines skipped\n";
    }
  }
  EXPECT_GE(files, 10u);
  EXPECT_GE(moves, 3u);  // the KUKA examples' PTP moves
}

// A small fixed program's files, so that a change in any language's output is seen in review.
// PROPS_UPDATE_GOLDEN=1 rewrites them.
TEST(Export, GoldenFiles) {
  const RobotModel robot = loadUrdfRobot(kNachi);
  Trajectory t;
  t.ok = true;
  const Eigen::VectorXd q0 = (Eigen::VectorXd(6) << 0.1, 0.2, -0.3, 0.4, 0.8, -0.6).finished();
  for (int i = 0; i < 6; ++i) {
    TrajectoryKnot k;
    k.q = q0 + Eigen::VectorXd::Constant(6, 0.01 * i);
    k.t_s = 0.5 * i;
    k.eased = i == 0 || i == 5;
    k.kind = i == 0 || i == 5 ? MoveKind::kLink
             : i == 1         ? MoveKind::kApproach
             : i == 4         ? MoveKind::kRetract
                              : MoveKind::kPolish;
    k.path = i == 5 ? -1 : 0;
    t.knots.push_back(k);
  }
  RobotProgram p = buildRobotProgram(
      t, robot.chain, Iso3::Identity(), poseFromXyzRpy(Vec3(1.2, 0, 0.4), Vec3(0, 0, 1.5)),
      Iso3::Identity(), poseFromXyzRpy(Vec3(0, 0, 0.2), Vec3::Zero()), {2}, {});
  p.name = "golden";
  p.robot = "nachi7601";
  p.header = "PROPS twin test program";
  p.validated = true;
  const fs::path dir = fs::path(PROPS_TEST_DATA) / "export_golden";
  const bool update = std::getenv("PROPS_UPDATE_GOLDEN") != nullptr;
  for (Language lang : allLanguages()) {
    const ExportedProgram out = writeProgram(lang, p);
    for (const ExportFile& f : out.files) {
      const fs::path file = dir / toString(lang) / f.name;
      if (update) {
        fs::create_directories(file.parent_path());
        std::ofstream(file, std::ios::binary) << f.text;
      }
      std::ifstream in(file, std::ios::binary);
      std::stringstream ss;
      ss << in.rdbuf();
      EXPECT_EQ(ss.str(), f.text) << file << " differs (PROPS_UPDATE_GOLDEN=1 rewrites it)";
    }
    expectRoundTrip(lang, p, robot.chain);
  }
}

TEST(Export, ReadersNameTheFileAndLineOfAMalformedLine) {
  try {
    readProgram(
        language("rapid"),
        {{"bad.mod", "MODULE m\n  CONST robtarget p1 := [[1,2,x],[1,0,0,0]];\nENDMODULE\n"}});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.mod:2"), std::string::npos) << e.what();
  }
  try {
    readProgram(language("inform"), {{"BAD.JBI", "/JOB\n//NAME BAD\n//POS\nC00000=1,2,3\n"}});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("BAD.JBI:4"), std::string::npos) << e.what();
  }
}

// The table of languages (twin/export/languages.cpp): each language once, by a name a folder can
// have, with its writer, reader, flags and branch; found by its name, and no other name is.
TEST(Languages, TheTableHoldsEachLanguageOnceWithItsFunctions) {
  std::set<std::string> names;
  for (const Language l : allLanguages()) {
    ASSERT_NE(l, nullptr);
    EXPECT_TRUE(names.insert(toString(l)).second) << toString(l);
    EXPECT_TRUE(l->write && l->read && l->flags && l->branch) << toString(l);
    EXPECT_GT(l->limits.max_lines, 0u) << toString(l);
    Language found = nullptr;
    EXPECT_TRUE(languageFrom(toString(l), found));
    EXPECT_EQ(found, l);
  }
  EXPECT_EQ(names.size(), 6u);
  Language untouched = allLanguages().front();
  EXPECT_FALSE(languageFrom("KRL", untouched));
  EXPECT_EQ(untouched, allLanguages().front());
  EXPECT_EQ(languageNameList(" or "), "nachi, krl, rapid, fanuc, inform or urscript");
}

}  // namespace
}  // namespace props
