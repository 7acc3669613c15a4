// props plan SCENARIO [--planner rrtconnect|bitrrt|lazyprm|prm] [--time-limit-s 1] [--seed N]
// [--grid [--grid-spacing M]] [--out DIR] [--json]: the good path alone (planners/good_path.h),
// as `props run` makes it: every polish point marked (marks.csv), the trajectory through the runs
// of free points with every move that is not polishing planned (good_path.csv), and its
// figures; with --grid also every point of the die's surface grid on the planned faces marked
// (grid_marks.csv). Nothing is stored in the database. Exit 0 when the final trajectory is free
// in the dense re-check and every move was found, 3 when not.

#include <filesystem>
#include <iostream>
#include <memory>

#include "twin/app/commands.h"
#include "twin/core/error.h"
#include "twin/files/atomic_file.h"
#include "twin/pipeline/cell_model.h"
#include "twin/pipeline/pipeline.h"
#include "twin/pipeline/report.h"
#include "twin/pipeline/stages.h"
#include "twin/pipeline/summary.h"

namespace props {
namespace {

namespace fs = std::filesystem;

struct PlanArgs {
  std::string scenario, planner, out;
  double time_limit_s = 0.0;  // 0: the scenario's
  long seed = -1;             // -1: the scenario's
  bool grid = false;
  double grid_spacing_m = 0.005;
  bool json = false;
  bool baseline = false;
};

void runPlan(const PlanArgs& args) {
  RunJob job = loadRunJob(args.scenario);
  PlanningParams& p = job.scenario.planning;
  p.good_path = true;
  if (!args.planner.empty() && !enumFrom(args.planner, p.planner)) {
    throw InputError("--planner: expected " + enumNameList<PlannerKind>(" or ") + ", got '" +
                     args.planner + "'");
  }
  if (args.time_limit_s > 0.0) p.time_limit_s = args.time_limit_s;
  if (args.seed >= 0) p.seed = static_cast<std::uint32_t>(args.seed);
  RunOptions ro;
  ro.out = args.out;
  ro.folder_tag = "plan";
  const fs::path dir = runFolder(job.scenario, ro);
  if (fs::exists(dir) && !fs::is_empty(dir)) {
    throw InputError("--out " + dir.string() + ": the folder exists and is not empty");
  }
  const CellModel cell(job);
  const GoodPath g = jobGoodPath(job, cell, args.baseline);
  fs::create_directories(dir);
  writeFileAtomically((dir / "marks.csv").string(), marksCsv(g.points));
  writeFileAtomically((dir / "good_path.csv").string(),
                      goodPathCsv(g.trajectory, job.robot.chain.dof()));
  nlohmann::json j = planJson(g.stats, g.failed_repairs);
  if (args.grid) {
    const std::vector<PointRecord> marks = jobGridMarks(job, cell, args.grid_spacing_m);
    writeFileAtomically((dir / "grid_marks.csv").string(), marksCsv(marks));
    long counts[3] = {0, 0, 0};
    for (const PointRecord& m : marks) ++counts[static_cast<int>(m.mark)];
    j["grid"] = {{"spacing_m", args.grid_spacing_m},
                 {"points", marks.size()},
                 {"free", counts[0]},
                 {"colliding", counts[1]},
                 {"unreachable", counts[2]},
                 {"file", (dir / "grid_marks.csv").string()}};
  }
  j["planner"] = toString(p.planner);
  j["seed"] = p.seed;
  j["time_limit_s"] = p.time_limit_s;
  j["knots"] = g.trajectory.knots.size();
  j["dir"] = dir.string();
  if (args.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    const GoodPathStats& s = g.stats;
    std::cout << "props plan: " << job.scenario.name << ": " << s.points
              << " polish points: " << s.free << " free (" << s.tilted << " tilted), "
              << s.colliding << " colliding, " << s.unreachable << " unreachable; " << s.polished
              << " polished in " << s.runs << " runs\n"
              << "moves: " << s.links << " (" << s.direct_links << " straight), " << s.repairs
              << " repaired by " << toString(p.planner) << ", " << s.repairs_solved << " solved\n"
              << "dense re-check: " << s.final_colliding_configurations << " of "
              << s.final_checked_configurations << " configurations collide\n"
              << "cycle " << s.cycle_time_s << " s (air " << s.air_time_s << " s)";
    if (s.baseline_planned) {
      std::cout << "; lift-and-move " << s.baseline_cycle_time_s << " s (air "
                << s.baseline_air_time_s << " s)";
    }
    std::cout << "\n"
              << "wrote " << (dir / "marks.csv").string() << " and "
              << (dir / "good_path.csv").string() << "\n";
    if (j.contains("grid")) {
      const nlohmann::json& gr = j["grid"];
      std::cout << "grid: " << gr["points"] << " points at " << args.grid_spacing_m
                << " m: " << gr["free"] << " free, " << gr["colliding"] << " colliding, "
                << gr["unreachable"] << " unreachable; wrote " << gr["file"].get<std::string>()
                << "\n";
    }
    for (const std::string& f : g.failed_repairs) std::cerr << "props plan: " << f << "\n";
  }
  if (!g.trajectory.ok || g.stats.final_colliding_configurations > 0 || !g.failed_repairs.empty()) {
    if (!g.trajectory.ok) std::cerr << "props plan: " << g.trajectory.failure << "\n";
    throw ExitStatus{3};
  }
}

}  // namespace

void addPlanCommand(CLI::App& app) {
  auto args = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plan",
      "The good path: polish points marked, runs cut around collisions, moves planned (OMPL)");
  cmd->add_option("SCENARIO", args->scenario, "The scenario file (.yaml)")->required();
  cmd->add_option("--planner", args->planner,
                  "rrtconnect, bitrrt, lazyprm or prm (default: the scenario's, rrtconnect)");
  cmd->add_option("--time-limit-s", args->time_limit_s,
                  "Per repair query (default: the scenario's, 1 s)")
      ->check(CLI::Range(1e-3, 600.0));
  cmd->add_option("--seed", args->seed, "The planners' seed (default: the scenario's, 1)")
      ->check(CLI::Range(0L, 4294967295L));
  cmd->add_flag("--grid", args->grid,
                "Also mark every point of the planned faces' surface grid (grid_marks.csv)");
  cmd->add_option("--grid-spacing", args->grid_spacing_m, "The grid's spacing, metres")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 1.0));
  cmd->add_option(
      "--out", args->out,
      "Folder for marks.csv and good_path.csv (default: results/runs/<scenario>-plan-<UTC time>/)");
  cmd->add_flag("--json", args->json, "Print the figures as one JSON object");
  cmd->add_flag("--baseline", args->baseline,
                "Also build and densely re-check the fixed lift-and-move trajectory, for "
                "comparison (baseline_* in the JSON)");
  cmd->callback([args] { runPlan(*args); });
}

}  // namespace props
