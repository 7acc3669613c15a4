// `props render`, `props video` and the images of `props run`, as a user runs them: the files
// they write, their JSON, determinism, and bad input that fails with exit 1 and writes nothing.
// They need an EGL display (surfaceless Mesa renders without a GPU) and ffmpeg for the video.

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include "cli_harness.h"

namespace {

using namespace props_cli;
const std::string kDefault = "scenarios/default.yaml";

fs::path scratch(const std::string& name) {
  return scratchPath("props_render_cli_", name);
}

std::string bytes(const fs::path& p) {
  return readAll(p);
}

TEST(RenderCli, WritesEachViewAndPrintsJson) {
  const fs::path dir = scratch("views");
  const Result r = props("render " + kDefault + " --views iso,top,grid --size 320x180 --out " +
                         dir.string() + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(has(r.out, "\"files\"")) << r.out;
  EXPECT_TRUE(has(r.out, "\"ms_per_frame\"")) << r.out;
  for (const char* view : {"iso", "top", "grid"}) {
    const fs::path png = dir / (std::string(view) + ".png");
    EXPECT_TRUE(has(r.out, png.string())) << r.out;
    ASSERT_TRUE(fs::exists(png)) << png;
    EXPECT_EQ(bytes(png).substr(1, 3), "PNG");
  }
  EXPECT_FALSE(fs::exists(dir / "front.png"));
}

TEST(RenderCli, SameScenarioRendersBitIdenticalPngs) {
  const fs::path a = scratch("same_a"), b = scratch("same_b"), moved = scratch("moved");
  ASSERT_EQ(props("render " + kDefault + " --size 320x180 --out " + a.string()).status, 0);
  ASSERT_EQ(props("render " + kDefault + " --size 320x180 --out " + b.string()).status, 0);
  for (const char* view : {"iso", "top", "front", "side"}) {
    const std::string name = std::string(view) + ".png";
    EXPECT_EQ(bytes(a / name), bytes(b / name)) << name;
  }
  // Other joints move the robot: the image changes.
  const Result r = props("render " + kDefault + " --views iso --size 320x180 --joints " +
                         "0.8,0.3,-0.2,0,0.5,0 --out " + moved.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(bytes(a / "iso.png"), bytes(moved / "iso.png"));
}

TEST(RenderCli, BadFlagsFailAndWriteNothing) {
  const fs::path dir = scratch("bad");
  const std::string base = "render " + kDefault + " --out " + dir.string();
  const std::pair<std::string, std::string> cases[] = {
      {" --size 12x7", "--size '12x7': expected WIDTHxHEIGHT, 16 to 8192 pixels each"},
      {" --size wide", "--size 'wide': expected WIDTHxHEIGHT"},
      {" --views iso,below",
       "--views: unknown item 'below' (expected iso, top, front, side, grid, die_closeup)"},
      {" --color-by speed", "--color-by: unknown colouring 'speed'"},
      {" --joints 1,2", "--joints: expected 6 joint values, got 2"},
      {" --joints 1,2,x,4,5,6", "--joints: 'x' is not a number"},
  };
  for (const auto& [flags, message] : cases) {
    const Result r = props(base + flags);
    EXPECT_EQ(r.status, 1) << flags << ": " << r.out;
    EXPECT_TRUE(has(r.out, message)) << flags << ": " << r.out;
  }
  EXPECT_EQ(props("render scenarios/none.yaml --out " + dir.string()).status, 1);
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_EQ(props("render " + kDefault).status, 2);  // --out is required
}

// A run folder as the pipeline writes one, made by hand: summary.json names the scenario,
// trajectory.csv (twin/pipeline/trajectory_file.h) holds a few knots.
fs::path recordedRun(const std::string& name, double seconds) {
  const fs::path dir = scratch(name);
  fs::create_directories(dir);
  std::ofstream(dir / "summary.json")
      << "{\"scenario\": {\"file\": \"" << kSource << "/" << kDefault << "\"}}\n";
  std::ofstream csv(dir / "trajectory.csv");
  csv << "t_s,path,point,global_point,pass,kind,eased,q1,q2,q3,q4,q5,q6,x_m,y_m,z_m,qw,qx,qy,qz\n";
  for (int i = 0; i <= static_cast<int>(seconds * 10); ++i) {
    const double t = 0.1 * i;
    csv << t << ",0," << i << "," << i << ",1,1,0," << 0.5 * t << ",0.2,-0.1,0," << t
        << ",0,1,0,1,1,0,0,0\n";
  }
  return dir;
}

// From a scenario: the robot along the die's planned paths, solved by the IK at every frame.
TEST(VideoCli, ScenarioPathBecomesAnMp4) {
  const fs::path dir = scratch("video_scenario");
  fs::create_directories(dir);
  const fs::path mp4 = dir / "path.mp4";
  const Result r =
      props("video " + kDefault + " --out " + mp4.string() + " --fps 0.2 --size 160x90");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(has(r.out, "wrote " + mp4.string())) << r.out;
  EXPECT_EQ(bytes(mp4).substr(4, 4), "ftyp");
}

TEST(VideoCli, BadInputFailsAndWritesNothing) {
  const fs::path run = recordedRun("video_bad", 0.5);
  const std::pair<std::string, std::string> cases[] = {
      {" --out " + (run / "v.avi").string(), "expected a .mp4 file"},
      {" --out " + (run / "v.mp4").string() + " --size 321x180", "expected even sizes"},
      {" --out " + (run / "v.mp4").string() + " --fps 0", "--fps: expected a rate in (0, 240]"},
      {" --out " + (run / "v.mp4").string() + " --view below", "--view: unknown item 'below'"},
  };
  for (const auto& [flags, message] : cases) {
    const Result r = props("video " + run.string() + flags);
    EXPECT_EQ(r.status, 1) << flags << ": " << r.out;
    EXPECT_TRUE(has(r.out, message)) << flags << ": " << r.out;
  }
  std::ofstream(run / "trajectory.csv")
      << "t_s,path,point,global_point,pass,kind,eased,q1,q2,q3,q4,q5,q6,x_m,y_m,z_m,qw,qx,qy,qz\n"
         "0,0,0,0,1,1,0,0,0,0\n";
  const Result short_row = props("video " + run.string() + " --out " + (run / "v.mp4").string());
  EXPECT_EQ(short_row.status, 1) << short_row.out;
  // A trajectory that would make terabytes of frames is refused before a frame is made.
  std::ofstream(run / "trajectory.csv", std::ios::trunc)
      << "t_s,path,point,global_point,pass,kind,eased,q1,q2,q3,q4,q5,q6,x_m,y_m,z_m,qw,qx,qy,qz\n"
         "0,0,0,0,1,1,0,0,0,0,0,0,0,1,0,1,1,0,0,0\n"
         "1e12,0,1,1,1,1,0,0,0,0,0,0,0,1,0,1,1,0,0,0\n";
  const Result huge = props("video " + run.string() + " --out " + (run / "v.mp4").string());
  EXPECT_EQ(huge.status, 1) << huge.out;
  EXPECT_TRUE(has(huge.out, (run / "trajectory.csv").string() + ": the trajectory lasts"))
      << huge.out;
  EXPECT_FALSE(fs::exists(run / "v.mp4"));
  EXPECT_FALSE(fs::exists(run / "v.avi"));
}

TEST(RunCli, ImagesShowTheWorkAndTheVideoDrawsTheRunsTrajectory) {
  // The run's images: the four views at home and the views at the start of each face's first
  // pass, each listed with the time it shows. `props video RUN_DIR` draws the knots of the run's
  // trajectory.csv and nothing else: cut the file short and the video follows it.
  const fs::path dir = scratch("run");
  const Result r = props("run " + kDefault + " --out " + dir.string() + " --db " +
                         (scratch("run_db") / "props.db").string());
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* view : {"iso", "top", "front", "side"}) {
    EXPECT_TRUE(fs::exists(dir / (std::string(view) + ".png"))) << view;
  }
  const nlohmann::json summary = nlohmann::json::parse(bytes(dir / "summary.json"));
  nlohmann::json images;
  for (const auto& stage : summary["stages"]) {
    if (stage["name"] == "images") images = stage;
  }
  ASSERT_EQ(images["status"], "ok") << images.dump();
  std::set<int> paths_shown;
  for (const auto& shot : images["images"]) {
    EXPECT_TRUE(fs::exists(dir / shot["file"].get<std::string>())) << shot.dump();
    if (shot["at"] == "t") {
      EXPECT_GT(shot["t_s"].get<double>(), 0.0) << shot.dump();
      paths_shown.insert(shot["path"].get<int>());
    }
  }
  // A moment at the start of each run of the good path.
  nlohmann::json trajectory;
  for (const auto& stage : summary["stages"]) {
    if (stage["name"] == "trajectory") trajectory = stage;
  }
  EXPECT_EQ(paths_shown.size(), trajectory["good_path"]["runs"].get<std::size_t>());
  EXPECT_GE(paths_shown.size(), summary["toolpaths"]["faces"].size());  // a face, at least one

  const std::string csv = bytes(dir / "trajectory.csv");
  const std::string sha = sha256sum(dir / "trajectory.csv");
  const std::string last = csv.substr(csv.rfind('\n', csv.size() - 2) + 1);
  const double duration = std::stod(last.substr(0, last.find(',')));
  const fs::path mp4 = scratch("run_video.mp4");
  const Result v =
      props("video " + dir.string() + " --out " + mp4.string() + " --fps 0.5 --size 160x90");
  ASSERT_EQ(v.status, 0) << v.out;
  const int frames = static_cast<int>(std::floor(duration * 0.5)) + 1;
  EXPECT_TRUE(has(v.out, std::to_string(frames) + " frames")) << v.out;
  EXPECT_TRUE(has(v.out, "trajectory_sha256 " + sha)) << v.out;
  EXPECT_EQ(bytes(mp4).substr(4, 4), "ftyp");
  // The first 2,001 lines only (2,000 knots): the video is as long as they are.
  std::size_t cut = 0;
  for (int line = 0; line < 2001; ++line) cut = csv.find('\n', cut) + 1;
  std::ofstream(dir / "trajectory.csv", std::ios::trunc) << csv.substr(0, cut);
  const std::string kept = csv.substr(0, cut);
  const std::string end = kept.substr(kept.rfind('\n', kept.size() - 2) + 1);
  const double shorter = std::stod(end.substr(0, end.find(',')));
  const Result cut_v =
      props("video " + dir.string() + " --out " + mp4.string() + " --fps 0.5 --size 160x90");
  ASSERT_EQ(cut_v.status, 0) << cut_v.out;
  EXPECT_TRUE(
      has(cut_v.out, std::to_string(static_cast<int>(std::floor(shorter * 0.5)) + 1) + " frames"))
      << cut_v.out;
  EXPECT_TRUE(has(cut_v.out, "2000 knots")) << cut_v.out;
}

}  // namespace
