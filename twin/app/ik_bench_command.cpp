// props ik-bench: solve rate and speed of the IK on random reachable poses and along joint-space
// paths, beside KDL's LMA with random restarts on the same poses in the same run. The workload
// and its protocol are bench/ik_bench.h's; this file parses the flags and prints.

#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "bench/ik_bench.h"
#include "twin/app/commands.h"
#include "twin/app/robot_options.h"

namespace props {
namespace {

struct BenchArgs {
  std::string urdf;
  int samples = 10000;
  std::uint64_t rng_seed = 1;
  double tol = 1e-5;
  bool json = false;
  bool no_kdl = false;
  RobotFlags robot;
};

nlohmann::json toJson(const bench::IkBenchResult& r) {
  nlohmann::json j;
  j["robot"] = r.robot;
  j["dof"] = r.dof;
  j["near_position"] = r.near_position;
  if (r.wrist_shifts_m) j["wrist_shifts_m"] = {r.wrist_shifts_m->first, r.wrist_shifts_m->second};
  j["tol"] = r.tol;
  j["samples"] = r.samples;
  j["solve_rate"] = r.solve_rate;
  j["mean_us"] = r.mean_us;
  j["p50_us"] = r.p50_us;
  j["p99_us"] = r.p99_us;
  j["mean_iters"] = r.mean_iters;
  j["max_pos_err_m"] = r.max_pos_err_m;
  j["max_rot_err_rad"] = r.max_rot_err_rad;
  j["path_steps"] = r.path_steps;
  j["path_failures"] = r.path_failures;
  j["path_jumps"] = r.path_jumps;
  j["path_max_step_ratio"] = r.path_max_step_ratio;
  j["path_us_per_step"] = r.path_us_per_step;
  j["kdl_lma_solve_rate"] = nullptr;
  j["kdl_lma_mean_us"] = nullptr;
  if (r.kdl_lma_solve_rate) {
    j["kdl_lma_solve_rate"] = *r.kdl_lma_solve_rate;
    j["kdl_lma_mean_us"] = *r.kdl_lma_mean_us;
    j["speedup_vs_kdl"] = *r.speedup_vs_kdl;
  }
  return j;
}

void runBench(const BenchArgs& args) {
  bench::IkBenchOptions options;
  options.urdf = args.urdf;
  options.robot = args.robot.options();
  options.samples = args.samples;
  options.rng_seed = args.rng_seed;
  options.tol = args.tol;
  options.kdl = !args.no_kdl;
  const bench::IkBenchResult r = bench::runIkBench(options);
  const nlohmann::json j = toJson(r);
  if (args.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s (%d joints, near position %s), tol %g, %d samples\n", r.robot.c_str(), r.dof,
              r.near_position ? "on" : "off", args.tol, args.samples);
  std::printf(
      "  random poses: solve rate %.5f, mean %.2f us, p50 %.2f us, p99 %.2f us, %.2f iterations\n",
      j["solve_rate"].get<double>(), r.mean_us, j["p50_us"].get<double>(),
      j["p99_us"].get<double>(), j["mean_iters"].get<double>());
  std::printf("  worst error of solved poses: %.3g m, %.3g rad\n", r.max_pos_err_m,
              r.max_rot_err_rad);
  std::printf("  paths: %d steps, %d failures, %d jumps, max step ratio %.3f, %.2f us per step\n",
              r.path_steps, r.path_failures, r.path_jumps, r.path_max_step_ratio,
              r.path_us_per_step);
  if (!j["kdl_lma_solve_rate"].is_null()) {
    std::printf("  KDL LMA with restarts: solve rate %.5f, mean %.1f us (%.1fx slower)\n",
                j["kdl_lma_solve_rate"].get<double>(), j["kdl_lma_mean_us"].get<double>(),
                j["speedup_vs_kdl"].get<double>());
  }
}

}  // namespace

void addIkBenchCommand(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd =
      app.add_subcommand("ik-bench", "Benchmark the IK on random poses and paths, beside KDL");
  cmd->add_option("--urdf", args->urdf, "The robot's URDF")->required();
  cmd->add_option("--samples", args->samples, "Random poses")->capture_default_str();
  cmd->add_option("--rng-seed", args->rng_seed, "Seed of the pose generator")
      ->capture_default_str();
  cmd->add_option("--tol", args->tol, "Position (m) and rotation (rad) tolerance")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "Print one JSON object");
  cmd->add_flag("--no-kdl", args->no_kdl, "Skip the KDL reference");
  args->robot.addTo(*cmd);
  cmd->callback([args] { runBench(*args); });
}

}  // namespace props
