// props simulate SCENARIO [--db FILE] [--out DIR] [--substep-hz 1000] [--json]: the physics
// twin. The die from its CAD file and its tool paths, the robot following them in Bullet with the
// compliant tool, every substep recorded, and the contact force validated pass by pass. The run
// goes into the database with its task and, as run.csv and run.json, into the run folder.
// Exit 0 when validated, 3 when the run completes but fails validation.

#include <iostream>
#include <memory>

#include "twin/app/commands.h"
#include "twin/app/robot_options.h"
#include "twin/app/simulate_stage.h"
#include "twin/cad/die_model.h"
#include "twin/core/error.h"
#include "twin/scenario/scenario_loader.h"

namespace props {
namespace {

struct SimulateArgs {
  std::string scenario;
  std::string db = "results/props.db";
  std::string out;
  double substep_hz = 1000.0;
  bool json = false;
};

void runSimulate(const SimulateArgs& args) {
  const Scenario s = loadScenario(args.scenario);
  const RobotModel robot = loadUrdfRobot(s.cell.robot.urdf_file, scenarioRobotOptions(s));
  if (s.cell.die.cad_file.empty()) throw InputError(args.scenario + ": the scenario has no die");
  const DieModel die = importScenarioDie(s);
  const std::vector<ToolPath> paths_D = planToolPaths(die, toolPathOptions(s));

  SimulateStageOptions o;
  o.substep_hz = args.substep_hz;
  o.out = args.out;
  o.db = args.db;
  const SimulateStageResult r = runSimulateStage(s, robot, die.mesh, paths_D, o);
  if (args.json) {
    std::cout << r.metrics.dump(2) << "\n";
  } else {
    std::cout << simulateText(r);
  }
  if (!r.validated) throw ExitStatus{3};
}

}  // namespace

void addSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate", "Simulate a scenario's tool paths in Bullet and validate the contact force");
  cmd->add_option("SCENARIO", args->scenario, "The scenario file (.yaml)")->required();
  cmd->add_option("--db", args->db, "The database the run is stored in")->capture_default_str();
  cmd->add_option("--out", args->out,
                  "Run folder (default: results/runs/<scenario>-sim-<UTC time>/)");
  cmd->add_option("--substep-hz", args->substep_hz, "Physics substep rate")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--json", args->json, "Print the run's metrics as one JSON object");
  cmd->callback([args] { runSimulate(*args); });
}

}  // namespace props
