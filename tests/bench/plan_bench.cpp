// The good path's figures (issue 15): plan time against the number of polish points, and the
// OMPL repair over many queries. Prints numbers; never a test. Usage:
//   props_plan_bench [SCENARIO] [--scales] [--repairs N] [--planner NAME] [--time-limit-s S]
// --scales: the scenario's die planned at three spacings (about 1k, 10k and 100k polish points)
//   and the good path planned for each, on one thread.
// --repairs N: N queries between the starts of the good path's runs (pairs drawn with a fixed
//   seed); those whose straight joint move collides go to OMPL: solved share, plan and simplify
//   time (p50, p95, max) and the joint-space length before and after simplification.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "planners/good_path.h"
#include "twin/cad/die_model.h"
#include "twin/core/enum_names.h"
#include "twin/core/kinematics.h"
#include "twin/core/mesh.h"
#include "twin/pipeline/pipeline.h"
#include "twin/pipeline/stages.h"
#include "twin/toolpath/tool_path_options.h"

namespace props {
namespace {

struct Models {
  CellCollision polish, air;
  Models(const RunJob& job, const TriangleMesh& die_W)
      : polish(job.robot, job.scenario.cell, die_W),
        air(job.robot, job.scenario.cell, die_W, airOptions()) {}
  static CellCollisionOptions airOptions() {
    CellCollisionOptions o;
    o.tip_against_die = true;
    return o;
  }
};

void scales(RunJob& job, const Models& m) {
  std::printf(
      "spacing_mm step_over_mm points free colliding unreachable runs rounds repairs "
      "repairs_solved repair_s plan_time_s final_colliding_configurations\n");
  const double settings[3][2] = {{4.0, 9.0}, {1.0, 3.0}, {0.35, 0.8}};
  for (const auto& st : settings) {
    Scenario s = job.scenario;
    s.process.spacing_m = st[0] * 1e-3;
    s.process.step_over_m = st[1] * 1e-3;
    const std::vector<ToolPath> paths_W =
        toolPathsInWorld(planToolPaths(job.die, toolPathOptions(s, job.die)), s.cell.die.X_WD);
    GoodPathOptions o = goodPathOptions(s);
    o.baseline = false;
    if (const char* t = std::getenv("PLAN_BENCH_TIME_LIMIT_S"))
      o.repair.time_limit_s = std::atof(t);
    const GoodPath g =
        planGoodPath(job.robot, s.cell, m.polish, m.air, paths_W, midRange(job.robot.chain), o);
    const GoodPathStats& r = g.stats;
    double repair_ms = 0.0;
    for (double t : r.repair_ms) repair_ms += t;
    std::printf("%.2f %.1f %ld %ld %ld %ld %d %d %ld %ld %.3f %.3f %ld\n", st[0], st[1], r.points,
                r.free, r.colliding, r.unreachable, r.runs, r.rounds, r.repairs, r.repairs_solved,
                1e-3 * repair_ms, r.plan_time_s, r.final_colliding_configurations);
    for (std::size_t i = 0; i < g.failed_repairs.size() && i < 3; ++i) {
      std::printf("  not planned: %s\n", g.failed_repairs[i].c_str());
    }
    if (g.failed_repairs.size() > 3) std::printf("  and %zu more\n", g.failed_repairs.size() - 3);
    std::fflush(stdout);
  }
}

void repairs(const RunJob& job, const Models& m, int n, const RepairOptions& ro) {
  GoodPathOptions o = goodPathOptions(job.scenario);
  o.baseline = false;
  const GoodPath g = planGoodPath(job.robot, job.scenario.cell, m.polish, m.air, job.paths_W,
                                  midRange(job.robot.chain), o);
  // The arm at each run's approach point (in the air, where the moves between runs end).
  std::vector<Eigen::VectorXd> starts;
  const auto& knots = g.trajectory.knots;
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    if (knots[k].path >= 0 && knots[k].point == 0 && knots[k + 1].point > 0) {
      starts.push_back(knots[k].q);
    }
  }
  if (starts.size() < 2) {
    std::printf("fewer than two runs: nothing to query\n");
    return;
  }
  JointPlanner planner(job.robot, m.air, ro);
  std::mt19937_64 rng(ro.seed);
  std::uniform_int_distribution<std::size_t> pick(0, starts.size() - 1);
  long straight = 0, planned = 0, solved = 0;
  std::vector<double> ms;
  double before = 0.0, after = 0.0;
  for (int i = 0; i < n; ++i) {
    std::size_t a = pick(rng), b = pick(rng);
    if (a == b) b = (b + 1) % starts.size();
    const RepairResult r = planner.plan(starts[a], starts[b]);
    if (r.direct) ++straight;
    if (!r.planned) continue;
    ++planned;
    ms.push_back(r.plan_ms);
    if (r.solved) {
      ++solved;
      before += r.length_before_rad;
      after += r.length_after_rad;
    }
  }
  std::printf(
      "planner %s, time limit %.3f s, %zu run starts, %d queries: %ld straight, %ld to "
      "OMPL, %ld solved (%.1f %%)\n",
      toString(ro.planner), ro.time_limit_s, starts.size(), n, straight, planned, solved,
      planned ? 100.0 * double(solved) / double(planned) : 100.0);
  std::printf(
      "plan + simplify ms: p50 %.2f p95 %.2f max %.2f; joint-space length before %.2f "
      "rad, after %.2f rad (solved queries)\n",
      percentile(ms, 50), percentile(ms, 95), percentile(ms, 100), before, after);
}

}  // namespace
}  // namespace props

int main(int argc, char** argv) {
  using namespace props;
  std::string scenario = std::string(PROPS_SOURCE_DIR) + "/scenarios/obstacle.yaml";
  bool do_scales = false;
  int n_repairs = 0;
  RepairOptions ro;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--scales")) {
      do_scales = true;
    } else if (!std::strcmp(argv[i], "--repairs") && i + 1 < argc) {
      n_repairs = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--planner") && i + 1 < argc) {
      if (!enumFrom(std::string(argv[++i]), ro.planner)) {
        std::fprintf(stderr, "--planner: expected %s\n", enumNameList<PlannerKind>(" or ").c_str());
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--time-limit-s") && i + 1 < argc) {
      ro.time_limit_s = std::atof(argv[++i]);
    } else {
      scenario = argv[i];
    }
  }
  RunJob job = loadRunJob(scenario);
  const TriangleMesh die_W = transformedMesh(job.die.mesh, job.scenario.cell.die.X_WD);
  const Models m(job, die_W);
  if (do_scales) scales(job, m);
  if (n_repairs > 0) repairs(job, m, n_repairs, ro);
  return 0;
}
