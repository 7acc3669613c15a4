// props ik-convergence --urdf FILE --out DIR: the paper's Fig. 8. Iterations of the
// deviation-function minimizing method to converge, against the convergence criterion (1e-2 to
// 1e-10), started from the near position (the virtual robot's branch of the pose's own
// configuration, with two position-deviation corrections) and from a fixed start without an
// initial-guess rule (the middle of the joint ranges, Kazerounian's method alone). The damped
// Newton refinement from the near position, which `props ik` uses, is shown beside them. The
// workload is bench/ik_convergence.h's; this file parses the flags and writes the CSV and PNG.

#include <filesystem>
#include <iostream>
#include <memory>

#include "bench/ik_convergence.h"
#include "twin/app/commands.h"
#include "twin/app/robot_options.h"
#include "twin/core/error.h"
#include "twin/files/atomic_file.h"
#include "twin/files/csv.h"
#include "twin/pipeline/report.h"
#include "twin/png/chart.h"

namespace props {
namespace {

struct ConvergenceArgs {
  std::string urdf, out;
  int samples = 200;
  int max_sweeps = 3000;
  std::uint64_t rng_seed = 1;
  RobotFlags robot;
};

void runConvergence(const ConvergenceArgs& args) {
  bench::IkConvergenceOptions options;
  options.urdf = args.urdf;
  options.robot = args.robot.options();
  options.samples = args.samples;
  options.max_sweeps = args.max_sweeps;
  options.rng_seed = args.rng_seed;
  const bench::IkConvergenceResult result = bench::runIkConvergence(options);

  std::string csv =
      "criterion,near_position_mean_iterations,near_position_converged,"
      "kazerounian_mean_iterations,kazerounian_converged,"
      "near_position_newton_mean_iterations,near_position_newton_converged\n";
  ChartSeries s_near{"NEAR POSITION + DEVIATION METHOD", {}, {}, {214, 39, 40}};
  ChartSeries s_plain{"DEVIATION METHOD (NO INITIAL GUESS RULE)", {}, {}, {31, 119, 180}};
  ChartSeries s_newton{"NEAR POSITION + NEWTON REFINEMENT", {}, {}, {44, 160, 44}};
  for (const bench::IkConvergenceRow& row : result.rows) {
    const double v[7] = {row.criterion,       row.near_mean,   row.near_converged,  row.plain_mean,
                         row.plain_converged, row.newton_mean, row.newton_converged};
    csv += csvRow(v, 7) + "\n";
    for (auto* s : {&s_near, &s_plain, &s_newton}) s->x.push_back(row.criterion);
    s_near.y.push_back(row.near_mean);
    s_plain.y.push_back(row.plain_mean);
    s_newton.y.push_back(row.newton_mean);
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(args.out, ec);
  if (ec) throw InputError(args.out + ": cannot create the folder: " + ec.message());
  const std::string csv_path = (fs::path(args.out) / "ik_convergence.csv").string();
  const std::string png_path = (fs::path(args.out) / "ik_convergence.png").string();
  ChartSpec spec;
  spec.title = "IK CONVERGENCE (" + result.robot + ", " + std::to_string(args.samples) + " POSES)";
  spec.x_label = "CONVERGENCE CRITERION (M AND RAD)";
  spec.y_label = "MEAN ITERATIONS";
  spec.log_x = true;
  spec.log_y = true;
  writePng(png_path, lineChart(spec, {s_near, s_plain, s_newton}));
  writeFileAtomically(csv_path, csv);
  std::cout << csv << "wrote " << csv_path << " and " << png_path << "\n";
}

}  // namespace

void addIkConvergenceCommand(CLI::App& app) {
  auto args = std::make_shared<ConvergenceArgs>();
  CLI::App* cmd = app.add_subcommand(
      "ik-convergence",
      "The paper's Fig. 8: iterations against the convergence criterion, CSV and PNG");
  cmd->add_option("--urdf", args->urdf, "The robot's URDF")->required();
  cmd->add_option("--out", args->out, "Folder for ik_convergence.csv and ik_convergence.png")
      ->required();
  cmd->add_option("--samples", args->samples, "Random reachable poses")->capture_default_str();
  cmd->add_option("--max-sweeps", args->max_sweeps, "Sweeps before a start counts as not converged")
      ->capture_default_str();
  cmd->add_option("--rng-seed", args->rng_seed, "Seed of the pose generator")
      ->capture_default_str();
  args->robot.addTo(*cmd);
  cmd->callback([args] { runConvergence(*args); });
}

}  // namespace props
