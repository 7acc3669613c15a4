// Render benchmark: the default cell (or a scenario given as the first argument) with its die
// and tool paths at 1280x720,
// the robot moving joint by joint, timed per frame: render and read back (ms_per_frame), and
// the parts (draw with glFinish, read back). Prints numbers; asserts nothing.
//   props_render_bench [SCENARIO] [--frames N] [--size WxH] [--samples S] [--view iso]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "twin/cad/die_model.h"
#include "twin/render/cell_scene.h"
#include "twin/render/gl_renderer.h"
#include "twin/scenario/scenario_loader.h"
#include "twin/urdf/urdf_loader.h"

using namespace props;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  std::string scenario_file = std::string(PROPS_SOURCE_DIR) + "/scenarios/default.yaml";
  int frames = 120, width = 1280, height = 720, samples = 4;
  std::string view = "iso";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else if (a == "--size" && i + 1 < argc) {
      std::sscanf(argv[++i], "%dx%d", &width, &height);
    } else if (a == "--samples" && i + 1 < argc) {
      samples = std::atoi(argv[++i]);
    } else if (a == "--view" && i + 1 < argc) {
      view = argv[++i];
    } else {
      scenario_file = a;
    }
  }
  const Scenario s = loadScenario(scenario_file);
  UrdfOptions uo;
  uo.package_paths = s.cell.robot.package_paths;
  uo.base_link = s.cell.robot.base_link;
  uo.tip_link = s.cell.robot.tip_link;
  const RobotModel robot = loadUrdfRobot(s.cell.robot.urdf_file, uo);
  CellScene cell(s.cell, robot);
  std::size_t path_points = 0;
  if (!s.cell.die.cad_file.empty()) {
    const DieModel die = importScenarioDie(s);
    cell.setDie(die.mesh);
    const std::vector<ToolPath> paths = planScenarioToolPaths(s, die);  // world frame
    cell.setToolPaths(paths, Iso3::Identity(), PathColoring{});
    for (const ToolPath& p : paths) path_points += p.points.size();
  }
  RendererOptions o;
  o.width = width;
  o.height = height;
  o.samples = samples;
  GlRenderer r(o);
  const Camera cam = presetCamera(view, cell.bounds(), static_cast<double>(width) / height);
  RgbImage img;
  r.render(cell.scene(), cam);  // warm-up: shader compilation
  std::vector<double> total, draw, read;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(robot.chain.dof());
  for (int f = 0; f < frames; ++f) {
    for (int j = 0; j < q.size(); ++j) q[j] = 0.5 * std::sin(0.05 * f + j);
    cell.setJoints(q);
    const auto t0 = Clock::now();
    r.clear(cell.scene().background);
    r.draw(cell.scene(), cam);
    r.finish();
    const auto t1 = Clock::now();
    r.read(img);
    const auto t2 = Clock::now();
    draw.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    read.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    total.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
  }
  auto stats = [](std::vector<double> v, const char* name) {
    std::sort(v.begin(), v.end());
    double mean = 0.0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    std::printf("%-13s mean %7.2f  median %7.2f  min %7.2f  p90 %7.2f ms\n", name, mean,
                v[v.size() / 2], v.front(), v[v.size() * 9 / 10]);
    return mean;
  };
  std::size_t triangles = 0;
  for (const SceneMesh& m : cell.scene().meshes) triangles += m.mesh.triangleCount();
  const char* threads = std::getenv("LP_NUM_THREADS");
  std::printf(
      "render_bench: %s, %dx%d, %d samples, %zu triangles, %zu path points (%zu drawn), view %s, "
      "%d frames, "
      "LP_NUM_THREADS=%s\n%s: %s\n",
      s.name.c_str(), width, height, r.samples(), triangles, path_points,
      cell.scene().lines.empty() ? std::size_t{0} : cell.scene().lines[0].points_W.size(),
      view.c_str(), frames, threads ? threads : "(default)", r.platform().c_str(),
      r.glRenderer().c_str());
  const double ms = stats(total, "ms_per_frame");
  stats(draw, "draw+finish");
  stats(read, "read back");
  std::printf("fps %.1f\n", 1000.0 / ms);
  return 0;
}
