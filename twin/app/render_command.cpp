// props render SCENARIO [--joints q1,...,qN] [--views iso,top,front,side,grid] [--size WxH]
//                       [--color-by kind|collision|force] --out DIR [--json]
// Images of the cell: DIR/<view>.png for each view; --json prints the files and the mean time to
// render and read back one frame (PNG encoding not counted).

#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "twin/app/commands.h"
#include "twin/core/error.h"
#include "twin/pipeline/pipeline.h"
#include "twin/pipeline/render_support.h"

namespace props {
namespace fs = std::filesystem;
namespace {

struct RenderArgs {
  std::string scenario;
  std::string joints;
  std::string views = "iso,top,front,side";
  std::string size = "1280x720";
  std::string color_by = "kind";
  std::string out;
  bool json = false;
};

Eigen::VectorXd parseJoints(const std::string& text, int dof) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(v)) {
      throw InputError("--joints: '" + item + "' is not a number");
    }
    values.push_back(v);
  }
  if (static_cast<int>(values.size()) != dof) {
    throw InputError("--joints: expected " + std::to_string(dof) + " joint values, got " +
                     std::to_string(values.size()));
  }
  return Eigen::Map<Eigen::VectorXd>(values.data(), dof);
}

void runRender(const RenderArgs& args) {
  // Every flag is checked before anything is loaded or written.
  int width = 0, height = 0;
  parseSize(args.size, "--size", false, width, height);
  ColorBy by = ColorBy::kKind;
  try {
    by = colorByFromString(args.color_by);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--color-by: ") + e.what());
  }
  const CellForRender c = loadCellForRender(args.scenario);
  const std::vector<std::string> views = parseList(args.views, "--views", viewNames(c.scenario));
  // At the arm's home (robot.home, else the joints' mid-range) unless --joints says otherwise.
  const Eigen::VectorXd q = args.joints.empty() ? scenarioHome(c.scenario, c.robot.chain)
                                                : parseJoints(args.joints, c.robot.chain.dof());
  if (!c.die_note.empty()) std::cerr << "props render: " << c.die_note << "\n";

  CellScene cell = makeCellScene(c, by, q);
  const PathColoring coloring = pathColoring(c.scenario, by);

  auto renderer = makeRenderer(width, height);
  const RenderedViews rendered =
      renderViews(*renderer, cell, views, coloring, c.scenario.outputs.cameras);
  std::error_code ec;
  fs::create_directories(args.out, ec);
  if (ec || !fs::is_directory(args.out)) {
    throw InputError(args.out + ": cannot create the folder");
  }
  const std::vector<std::string> files = writeViews(rendered, args.out);
  if (args.json) {
    std::cout << nlohmann::json{{"files", files}, {"ms_per_frame", rendered.ms_per_frame}}.dump(2)
              << "\n";
  } else {
    for (const std::string& f : files) std::cout << "wrote " << f << "\n";
    std::cout << "ms_per_frame " << rendered.ms_per_frame << " (" << width << "x" << height << ", "
              << renderer->platform() << ": " << renderer->glRenderer() << ")\n";
  }
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Images of the cell (offscreen, EGL)");
  cmd->add_option("SCENARIO", args->scenario, "The scenario file (.yaml)")->required();
  cmd->add_option("--joints", args->joints, "The robot's joints q1,...,qN (radians, metres)");
  cmd->add_option("--views", args->views,
                  "Views: iso, top, front, side, grid (2x2) or the scenario's cameras")
      ->capture_default_str();
  cmd->add_option("--size", args->size, "Image size WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--color-by", args->color_by, "Tool path colour: kind, collision or force")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Folder for <view>.png")->required();
  cmd->add_flag("--json", args->json, "Print {files, ms_per_frame} as JSON");
  cmd->callback([args] { runRender(*args); });
}

}  // namespace props
