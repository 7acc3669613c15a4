// The pipeline's files and shared pieces: trajectory.csv read back is the trajectory bit for bit
// and its SHA-256 is FIPS 180-4's; a video's frames are the trajectory sampled as the physics
// stage commands it; run samples survive their compact encoding bit for bit, and a corrupt block
// is refused naming where it came from.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/unit/default_cell.h"
#include "twin/core/error.h"
#include "twin/core/kinematics.h"
#include "twin/core/sha256.h"
#include "twin/db/sample_codec.h"
#include "twin/pipeline/pipeline.h"
#include "twin/pipeline/render_support.h"
#include "twin/pipeline/stages.h"
#include "twin/pipeline/trajectory_file.h"
#include "twin/scenario/scenario_loader.h"
#include "twin/urdf/urdf_loader.h"

namespace props {
namespace {

namespace fs = std::filesystem;

TEST(RunJob, TheRobotsHomeMustFitItsChain) {
  // robot.home: one value per joint, inside each joint's limits; else an error naming the key.
  const std::string root = PROPS_SOURCE_DIR;
  std::string text;
  {
    std::ifstream in(root + "/scenarios/default.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  ASSERT_NE(text.find("../models"), std::string::npos);
  auto write = [&](const std::string& name, const std::string& home) {
    std::string t = text;
    for (auto p = t.find("../models"); p != std::string::npos; p = t.find("../models"))
      t.replace(p, 9, root + "/models");
    t.replace(t.find("  tip: tool0\n"), 12, "  tip: tool0\n  home_deg: " + home + "\n");
    const std::string file = (std::filesystem::temp_directory_path() / (name + ".yaml")).string();
    std::ofstream(file) << t;
    return file;
  };
  auto error = [](const std::string& file) {
    try {
      loadRunJob(file);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string few = write("props_home_few", "[0, 10, 20]");
  EXPECT_NE(error(few).find("key 'robot.home': expected 6 joint values"), std::string::npos)
      << error(few);
  const std::string far = write("props_home_far", "[0, 10, 20, 0, 0, 400]");
  EXPECT_NE(error(far).find("is outside its limits"), std::string::npos) << error(far);
  const RunJob job = loadRunJob(write("props_home_ok", "[0, 10, 20, 0, -30, 0]"));
  const Eigen::VectorXd home = jobHome(job);
  ASSERT_EQ(home.size(), 6);
  EXPECT_NEAR(home[4], -30.0 * M_PI / 180.0, 1e-15);
}

TEST(Sha256, KnownDigests) {
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // 56 bytes: the padding takes a second block.
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  // (checked against Python's hashlib)
  EXPECT_EQ(sha256Hex(std::string(1000, 'a')),
            "41edece42d63e8d9bf515a9ba6932e1c20cbc9f5a5d134645adb5db1b9737ea3");
}

// A short trajectory of the default robot: a straight 100 mm line in front of it.
Trajectory lineTrajectory(const Scenario& s, const RobotModel& robot) {
  Eigen::VectorXd q0 = midRange(robot.chain);
  q0[1] += 0.3;
  q0[2] -= 0.2;
  q0[4] += 0.6;
  const Iso3 X_WC0 =
      s.cell.robot.X_WB * forwardKinematics(robot.chain, q0) * s.cell.tool.X_FT * s.cell.tool.X_TC;
  ToolPath path;
  for (int i = 0; i <= 10; ++i) {
    ToolPathPoint p;
    p.p_P = X_WC0.translation() + i * Vec3(0.0, 0.01, 0.0);
    p.axis_P = X_WC0.linear().col(2);
    p.n_P = -p.axis_P;
    p.feed_m_per_s = 0.05;
    p.kind = i == 0 ? MoveKind::kApproach : MoveKind::kPolish;
    path.points.push_back(p);
  }
  return buildTrajectory(robot, s.cell, {path}, q0, trajectoryOptions(s));
}

using Default = DefaultCell;

TEST(TrajectoryFile, ReadBackIsTheTrajectoryBitForBit) {
  const Default d;
  const Trajectory t = lineTrajectory(d.scenario, d.robot);
  ASSERT_TRUE(t.ok) << t.failure;
  const fs::path file = fs::temp_directory_path() / "props_trajectory_test.csv";
  const std::string csv = trajectoryCsv(t, 6);
  std::ofstream(file) << csv;
  const Trajectory back = readTrajectoryCsv(file.string(), 6);
  ASSERT_EQ(back.knots.size(), t.knots.size());
  for (std::size_t k = 0; k < t.knots.size(); ++k) {
    EXPECT_EQ(back.knots[k].t_s, t.knots[k].t_s);
    EXPECT_EQ(back.knots[k].q, t.knots[k].q);
    EXPECT_EQ(back.knots[k].kind, t.knots[k].kind);
    EXPECT_EQ(back.knots[k].eased, t.knots[k].eased);
    EXPECT_EQ(back.knots[k].global_point, t.knots[k].global_point);
    EXPECT_EQ(back.knots[k].X_WC.translation(), t.knots[k].X_WC.translation());
    EXPECT_LT((back.knots[k].X_WC.linear() - t.knots[k].X_WC.linear()).norm(), 1e-15);
  }
  // A row with a bad kind names the file and line.
  std::string bad = csv;
  const std::size_t row2 = bad.find('\n') + 1;
  const std::size_t kind = [&] {
    std::size_t at = row2;
    for (int c = 0; c < 5; ++c) at = bad.find(',', at) + 1;
    return at;
  }();
  bad.replace(kind, 1, "7");
  std::ofstream(file) << bad;
  try {
    readTrajectoryCsv(file.string(), 6);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string() + ":2: kind"), std::string::npos)
        << e.what();
  }
}

TEST(TrajectoryMotion, FramesAreTheTrajectorySampledAtTheFrameRate) {
  const Default d;
  const Trajectory t = lineTrajectory(d.scenario, d.robot);
  ASSERT_TRUE(t.ok);
  const double fps = 30.0;
  const Motion m = trajectoryMotion(t, 11, fps);
  ASSERT_EQ(m.frames.size(), static_cast<std::size_t>(std::floor(t.duration_s() * fps)) + 1);
  EXPECT_EQ(m.duration_s, t.duration_s());
  Eigen::VectorXd q, qd;
  for (const MotionFrame& f : m.frames) {
    sampleTrajectory(t, f.t_s, 1, q, qd);
    EXPECT_EQ(f.q, q) << "t " << f.t_s;
    EXPECT_TRUE(std::isnan(f.force_n));
  }
  EXPECT_EQ(m.frames.front().q, t.knots.front().q);
}

TEST(SampleCodec, SamplesComeBackBitForBit) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<RunSample> in(5000);
  for (std::size_t i = 0; i < in.size(); ++i) {
    RunSample& x = in[i];
    x.t_s = 0.001 * static_cast<double>(i + 1);
    x.path = static_cast<int>(i / 1000);
    x.point = static_cast<int>(i % 1000) / 10;
    x.global_point = x.path * 100 + x.point;
    x.pass = -3 + static_cast<int>(i / 700);
    x.kind = static_cast<MoveKind>(i % 4);
    x.contacts = static_cast<int>(i % 5);
    x.force_n = 20.0 + g(rng);
    x.lateral_force_n = i % 3 ? -0.0 : std::numeric_limits<double>::quiet_NaN();
    x.compression_m = 0.005 + 1e-6 * g(rng);
    x.spring_force_n = 1e300 * g(rng);
    x.p_WC_cmd = Vec3(1.2 + 1e-5 * static_cast<double>(i), g(rng), -g(rng));
    x.p_WC = x.p_WC_cmd + 1e-9 * Vec3(g(rng), g(rng), g(rng));
    x.p_W_contact = Vec3(std::numeric_limits<double>::infinity(), 0.0, g(rng));
    x.joint_error_rad = 1e-7 * std::abs(g(rng));
  }
  std::vector<RunSample> out;
  const std::string bytes = encodeSamples(in.data(), in.size(), 0.001);
  EXPECT_EQ(decodeSamples(bytes, "blob", out), 0.001);
  ASSERT_EQ(out.size(), in.size());
  auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (std::size_t i = 0; i < in.size(); ++i) {
    const RunSample &a = in[i], &b = out[i];
    EXPECT_TRUE(a.path == b.path && a.point == b.point && a.global_point == b.global_point &&
                a.pass == b.pass && a.kind == b.kind && a.contacts == b.contacts)
        << i;
    for (auto [x, y] : {std::pair{a.t_s, b.t_s},
                        {a.force_n, b.force_n},
                        {a.lateral_force_n, b.lateral_force_n},
                        {a.compression_m, b.compression_m},
                        {a.spring_force_n, b.spring_force_n},
                        {a.joint_error_rad, b.joint_error_rad},
                        {a.p_WC.x(), b.p_WC.x()},
                        {a.p_WC_cmd.z(), b.p_WC_cmd.z()},
                        {a.p_W_contact.x(), b.p_W_contact.x()}}) {
      EXPECT_TRUE(same(x, y)) << i;
    }
  }
  // run.samples: the run in blocks, a block a pass; read back whole, or refused naming the file.
  const fs::path file = fs::temp_directory_path() / "props_pipeline_test.samples";
  const std::string whole = sampleFile(encodeSampleBlocks(in, 0.001));
  std::ofstream(file, std::ios::binary) << whole;
  double substep = 0.0;
  const std::vector<RunSample> back = readSampleFile(file.string(), &substep);
  EXPECT_EQ(substep, 0.001);
  ASSERT_EQ(back.size(), in.size());
  EXPECT_TRUE(same(back.back().force_n, in.back().force_n));
  EXPECT_EQ(back[4321].pass, in[4321].pass);
  std::ofstream(file, std::ios::binary | std::ios::trunc) << whole.substr(0, whole.size() - 100);
  try {
    readSampleFile(file.string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(file.string() + ": corrupt run samples", 0), 0u)
        << e.what();
  }
  // Cut short or with a byte changed inside a channel: refused, naming the block.
  for (const std::string& broken :
       {bytes.substr(0, bytes.size() - 9), bytes.substr(0, 20),
        std::string(bytes).replace(bytes.size() / 2, 1, 1, char(bytes[bytes.size() / 2] ^ 0x5a))}) {
    std::vector<RunSample> none;
    try {
      decodeSamples(broken, "run 3, block 1", none);
      FAIL() << "no error";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("run 3, block 1: corrupt run samples", 0), 0u)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace props
