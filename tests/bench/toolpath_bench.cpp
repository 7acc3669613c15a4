// Tool-path planning speed: polish points per second for each pattern on a die (default the
// phone cover's pocket faces), best of three runs. Usage:
//   props_toolpath_bench [FILE [FACES]] [--stepover M] [--spacing M] [--tip-radius M]
// FACES is a comma-separated list (default: every face).

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

#include "twin/cad/die_model.h"

int main(int argc, char** argv) {
  using namespace props;
  std::string file = std::string(PROPS_SOURCE_DIR) + "/models/dies/phone_cover/phone_cover.step";
  std::string faces = "6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,21,22";
  double stepover = 0.005, spacing = 0.001, tip = 0.01;
  int positional = 0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--stepover") && i + 1 < argc) {
      stepover = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--spacing") && i + 1 < argc) {
      spacing = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--tip-radius") && i + 1 < argc) {
      tip = std::atof(argv[++i]);
    } else if (positional == 0) {
      file = argv[i];
      faces.clear();
      ++positional;
    } else {
      faces = argv[i];
    }
  }
  const DieModel die = importDie(file);
  ToolPathOptions o;
  o.step_over_m = stepover;
  o.spacing_m = spacing;
  o.tip_radius_m = tip;
  std::stringstream in(faces);
  std::string item;
  while (std::getline(in, item, ',')) o.faces.push_back(std::stoi(item));
  std::printf("%s: %zu faces planned, step-over %g m, spacing %g m\n", file.c_str(),
              o.faces.empty() ? die.faces.size() : o.faces.size(), stepover, spacing);
  std::printf("%-8s %10s %8s %12s %16s %10s %10s\n", "pattern", "polish", "passes", "best_s",
              "points_per_s", "air_m", "air_index_m");
  for (const std::string p : {"zigzag", "oneway", "contour", "spiral"}) {
    o.pattern = p;
    double best = 1e30;
    ToolPathStats stats;
    for (int run = 0; run < 3; ++run) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::vector<ToolPath> paths = planToolPaths(die, o);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      best = std::min(best, s);
      stats = toolPathStats(paths);
    }
    // The air moves with the faces in index order, for comparison with the planned sequence.
    ToolPathOptions unordered = o;
    unordered.order_faces = false;
    const double air_unordered = toolPathStats(planToolPaths(die, unordered)).air_length_m;
    std::printf("%-8s %10zu %8d %12.4f %16.0f %10.3f %10.3f\n", p.c_str(), stats.polish_points,
                stats.passes, best, static_cast<double>(stats.polish_points) / best,
                stats.air_length_m, air_unordered);
  }
  return 0;
}
