// props toolpath FILE --pattern P --stepover M --spacing M --approach-height M --feed M_PER_S
//   [--faces 0,3,...] [--tip-radius M] [--chord-tol M] [--lead-deg A] [--tilt-deg A]
//   [--grid-spacing M --grid-out GRID.csv] --out POINTS.csv [--json]
// Polishing tool paths on a die's exact faces, written as CSV, with a summary.

#include <chrono>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "twin/app/commands.h"
#include "twin/cad/die_model.h"
#include "twin/core/error.h"
#include "twin/files/atomic_file.h"
#include "twin/files/csv.h"
#include "twin/pipeline/report.h"
#include "twin/toolpath/patterns.h"

namespace props {
namespace {

struct ToolpathArgs {
  std::string file;
  std::string faces;
  std::string pattern;
  ToolPathOptions options;
  double lead_deg = 0.0, tilt_deg = 0.0;
  double mesh_tol_m = 1e-4;
  double grid_spacing_m = 0.0;
  std::string grid_out;
  std::string out;
  bool json = false;
};

std::string parsePattern(const std::string& name) {
  if (patternNamed(name)) return name;
  throw InputError("--pattern: expected " + patternNameList(" or ") + ", got '" + name + "'");
}

std::vector<int> parseFaces(const std::string& list) {
  std::vector<int> faces;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    int f = -1;
    try {
      f = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size()) {
      throw InputError("--faces: '" + item + "' is not a face index (expected e.g. 0,3,7)");
    }
    faces.push_back(f);
  }
  if (faces.empty()) throw InputError("--faces: no face index given");
  return faces;
}

void runToolpath(ToolpathArgs args) {
  args.options.pattern = parsePattern(args.pattern);
  if (!args.faces.empty()) args.options.faces = parseFaces(args.faces);
  args.options.lead_rad = args.lead_deg * M_PI / 180.0;
  args.options.tilt_rad = args.tilt_deg * M_PI / 180.0;
  if (!args.grid_out.empty() && !(args.grid_spacing_m > 0)) {
    throw InputError("--grid-out needs --grid-spacing");
  }
  CadImportOptions import;
  import.chordal_tol_m = args.mesh_tol_m;
  const DieModel die = importDie(args.file, import);

  const auto started = std::chrono::steady_clock::now();
  const std::vector<ToolPath> paths = planToolPaths(die, args.options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  std::vector<int> faces = args.options.faces;
  if (faces.empty()) {
    for (const DieFace& f : die.faces) faces.push_back(f.index);
  }
  const std::vector<double> coverage = faceCoverage(die, paths, faces, args.options.tip_radius_m);
  std::vector<SurfaceGridPoint> grid;
  if (!args.grid_out.empty()) grid = surfaceGrid(die, args.grid_spacing_m, faces);

  // Everything is computed before anything is written.
  writeFileAtomically(args.out, toolPathCsv(paths));
  if (!args.grid_out.empty()) writeFileAtomically(args.grid_out, surfaceGridCsv(grid));

  const ToolPathStats stats = toolPathStats(paths);
  nlohmann::json j;
  j["file"] = die.file;
  j["pattern"] = args.pattern;
  j["faces"] = faces;
  j["points"] = stats.points;
  j["polish_points"] = stats.polish_points;
  j["passes"] = stats.passes;
  j["path_length_m"] = stats.length_m;
  j["polish_length_m"] = stats.polish_length_m;
  j["air_move_length_m"] = stats.air_length_m;
  double min_cov = 1.0, area = 0.0, covered = 0.0;
  nlohmann::json per_face = nlohmann::json::object();
  for (std::size_t k = 0; k < faces.size(); ++k) {
    per_face[std::to_string(faces[k])] = coverage[k];
    min_cov = std::min(min_cov, coverage[k]);
    const double a = die.faces[static_cast<std::size_t>(faces[k])].area_m2;
    area += a;
    covered += a * coverage[k];
  }
  j["coverage"] = area > 0 ? covered / area : 0.0;
  j["coverage_min_face"] = min_cov;
  j["coverage_per_face"] = per_face;
  j["tip_radius_m"] = args.options.tip_radius_m;
  j["stepover_m"] = args.options.step_over_m;
  j["spacing_m"] = args.options.spacing_m;
  j["plan_seconds"] = seconds;
  j["polish_points_per_s"] = seconds > 0 ? static_cast<double>(stats.polish_points) / seconds : 0.0;
  j["out"] = args.out;
  if (!args.grid_out.empty()) {
    j["grid_points"] = grid.size();
    j["grid_out"] = args.grid_out;
  }
  if (args.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << stats.points << " points (" << stats.polish_points << " polish) in "
              << stats.passes << " passes on " << faces.size() << " faces; path " << stats.length_m
              << " m, air moves " << stats.air_length_m << " m; coverage "
              << j["coverage"].get<double>() << " (lowest face " << min_cov << ")\n"
              << "written to " << args.out << "\n";
  }
}

}  // namespace

void addToolpathCommand(CLI::App& app) {
  auto args = std::make_shared<ToolpathArgs>();
  CLI::App* cmd = app.add_subcommand(
      "toolpath", "Polishing tool paths on a die's exact faces (IGES or STEP), as CSV");
  cmd->add_option("FILE", args->file, "The die's CAD file (.iges/.igs, .step/.stp)")->required();
  cmd->add_option("--faces", args->faces, "Face indices, comma separated (default: every face)");
  cmd->add_option("--pattern", args->pattern, patternNameList(" or "))->required();
  cmd->add_option("--stepover", args->options.step_over_m, "Distance between passes, metres")
      ->required()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--spacing", args->options.spacing_m, "Largest point spacing, metres")
      ->required()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--approach-height", args->options.approach_height_m,
                  "Approach and retract height along the normal, metres")
      ->required()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--feed", args->options.feed_m_per_s, "Feed rate, m/s")
      ->required()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--tip-radius", args->options.tip_radius_m, "Tool tip radius, metres")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--chord-tol", args->options.chord_tol_m,
                  "Largest distance of the chord between points from the surface, metres")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--lead-deg", args->lead_deg, "Lead angle (toward the feed), degrees");
  cmd->add_option("--tilt-deg", args->tilt_deg, "Tilt angle (about the feed), degrees");
  cmd->add_option("--mesh-tol", args->mesh_tol_m, "Chordal tolerance of the mesh used for coverage")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--grid-spacing", args->grid_spacing_m, "Spacing of the surface grid, metres")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--grid-out", args->grid_out, "Write the surface grid to this CSV");
  cmd->add_option("--out", args->out, "The points CSV to write")->required();
  cmd->add_flag("--json", args->json, "Print the summary as JSON");
  cmd->callback([args] { runToolpath(*args); });
}

}  // namespace props
