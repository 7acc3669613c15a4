// props info FILE [--json]: what a URDF or a scenario describes.

#include <filesystem>
#include <iostream>
#include <memory>

#include "twin/app/commands.h"
#include "twin/app/robot_options.h"
#include "twin/core/error.h"
#include "twin/pipeline/report.h"
#include "twin/scenario/scenario_loader.h"

namespace props {
namespace {

struct InfoArgs {
  std::string file;
  bool json = false;
  RobotFlags robot;
};

bool isScenario(const std::string& file) {
  const std::string ext = std::filesystem::path(file).extension().string();
  return ext == ".yaml" || ext == ".yml";
}

void runInfo(const InfoArgs& args) {
  if (isScenario(args.file)) {
    const Scenario s = loadScenario(args.file);
    const RobotModel robot =
        loadUrdfRobot(s.cell.robot.urdf_file, scenarioRobotOptions(s, args.robot));
    if (args.json) {
      std::cout << scenarioJson(s, robot).dump(2) << "\n";
      return;
    }
    std::cout << "scenario " << s.name << "  (" << s.file << ")\n";
    std::cout << "die " << s.cell.die.name << ": " << s.cell.die.cad_file << " ["
              << toString(s.cell.die.unit) << "]\n";
    for (const CellPart& p : s.cell.parts) {
      std::cout << "part " << p.name << " (" << toString(p.kind) << "): " << p.shape_P.pieces.size()
                << " polyhedra\n";
    }
    std::cout << "tool " << s.cell.tool.name << ": " << toString(s.cell.tool.tip_shape)
              << " tip r = " << s.cell.tool.tip_radius_m << " m, spring "
              << s.cell.tool.compliance.stiffness_n_per_m << " N/m\n";
    std::cout << "process: " << s.process.pattern << ", feed " << s.process.feed_rate_m_per_s
              << " m/s, force " << s.process.force_target_n << " +- " << s.process.force_tolerance_n
              << " N\n\n";
    std::cout << robotText(robot);
    return;
  }
  const RobotModel robot = loadUrdfRobot(args.file, args.robot.options());
  if (args.json) {
    std::cout << robotJson(robot).dump(2) << "\n";
  } else {
    std::cout << robotText(robot);
  }
}

}  // namespace

void addInfoCommand(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "info",
      "Describe a URDF or a scenario: chain, joint limits, ZRP table, link polyhedra, wrist axes");
  cmd->add_option("FILE", args->file, "A URDF (.urdf) or a scenario (.yaml)")->required();
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  args->robot.addTo(*cmd);
  cmd->callback([args] { runInfo(*args); });
}

}  // namespace props
