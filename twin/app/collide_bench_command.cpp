// props collide-bench [--scenario FILE] [--json] [--cell-only] [--split-aspect A] [--die-max-edge
// L] [--die-depth H] [--eps-per part|member] [--miss parts|members]: the pierce-point method (at
// its calibrated eps_d), the hybrid and the exact check in one run, on two workloads:
//  - random convex polytope pairs (tangent planes of ellipsoids of aspect 1 to 5, 0.05-0.5 m),
//    most placed near contact (touching distance found along a random direction, then moved by
//    up to 2 % of the smaller part's radius either way), the rest anywhere from deep overlap to
//    half a radius apart;
//  - the scenario's robot links and tool against its die and cell parts and each other, at random
//    configurations within the joint limits (the broad phase's candidate pairs), the cell's
//    geometry (pieces split to an aspect, the die's shell of prisms) the same for every method.
// Each workload is split: the first part calibrates eps_d (the largest margin a colliding pair
// needed, eq. 3-5; on the cell, calibratePierce), the rest is scored. Confusion matrices are
// against the exact check; on the cell, per member pair, per pair of parts and per configuration.
// The workloads and their scoring are bench/collide_bench.h's; this file parses the flags and
// prints.

#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "bench/collide_bench.h"
#include "twin/app/commands.h"

namespace props {
namespace {

using nlohmann::json;

struct BenchArgs {
  bench::CollideBenchOptions bench;
  bool json = false;
};

void printMethod(const char* name, const json& m, double exact_ns) {
  const json& c = m["confusion"];
  std::printf(
      "  %-7s missed %6ld  false %6ld (%.3f %% of free)  of %ld colliding, %ld free;  "
      "%8.1f ns/pair (%.1fx exact)\n",
      name, c["missed"].get<long>(), c["false_alarms"].get<long>(),
      100.0 * c["false_alarm_rate_of_free"].get<double>(),
      c["collide_and_reported"].get<long>() + c["missed"].get<long>(),
      c["false_alarms"].get<long>() + c["free_and_clear"].get<long>(),
      m["ns_per_pair"].get<double>(), exact_ns / m["ns_per_pair"].get<double>());
}

// Each workload's confusion and cost by method, and its near-miss error.
void printWorkloads(const json& out) {
  for (const char* w : {"random_pairs", "cell"}) {
    if (!out.contains(w)) continue;
    const json& j = out[w];
    std::printf("%s: %ld pairs scored\n", w, j["pairs_scored"].get<long>());
    const double exact_ns = j["exact"]["ns_per_pair"].get<double>();
    for (const char* m : {"pierce", "hybrid", "exact"}) printMethod(m, j[m], exact_ns);
    const json& e = j["near_miss_error_m"];
    if (!e.empty()) {
      std::printf(
          "  near-miss error (eq. 3), m: p50 %.2e  p90 %.2e  p99 %.2e  max %.2e (%ld pairs)\n",
          e["p50"].get<double>(), e["p90"].get<double>(), e["p99"].get<double>(),
          e["max"].get<double>(), e["count"].get<long>());
    }
  }
}

// The cell workload: its geometry, the configurations that collide, collides(q) by method, and
// the distances and margins eps_d is calibrated from.
void printCell(const json& c) {
  const json& g = c["geometry"];
  std::printf("cell geometry: split aspect %g, die edges <= %g m, die %s, shell depth %g m\n",
              g["split_aspect"].get<double>(), g["die_max_edge_m"].get<double>(),
              g["die_solid"].get<bool>() ? "solid" : "open (flat triangles)",
              g["die_shell_depth_m"].get<double>());
  std::printf(
      "cell: %d robot pieces, %d static pieces, %d die triangles (%s), %d self pairs (%d more "
      "left out as always colliding)\n",
      c["robot_pieces"].get<int>(), c["static_pieces"].get<int>(), c["die_triangles"].get<int>(),
      c["die"].get<std::string>().c_str(), c["self_pairs"].get<int>(),
      c["self_pairs_always_colliding"].get<int>());
  std::printf("  %ld of %d configurations collide; largest eps_d needed %.4f m\n",
              c["configurations_colliding"].get<long>(), c["configurations_scored"].get<int>(),
              c["eps_d"]["largest_needed_m"].get<double>());
  for (const char* m : {"exact", "hybrid", "pierce"}) {
    const json& q = c["collides_q"][m];
    std::printf(
        "  collides(q) %-7s %10.0f configurations/s (%.2f us), missed %ld, false %ld (%.2f %% of "
        "free configurations)\n",
        m, q["configs_per_s"].get<double>(), q["us_per_config"].get<double>(),
        q["configurations"]["missed"].get<long>(), q["configurations"]["false_alarms"].get<long>(),
        100.0 * q["configurations"]["false_alarm_rate_of_free"].get<double>());
  }
  const json& in = c["collides_q"]["inside_die"];
  std::printf(
      "  inside the die's solid (exact): %ld pieces in %ld configurations (%ld with no other "
      "contact); %ld point-in-solid tests\n",
      in["contacts"].get<long>(), in["configurations"].get<long>(),
      in["configurations_with_no_other_contact"].get<long>(),
      in["point_in_solid_tests"].get<long>());
  const json& floor = c["pierce"]["free_pairs_within_eps_d"];
  std::printf("  eps_d per %s; free pairs nearer than their eps_d: %ld (%.2f %% of free)\n",
              c["eps_d"]["per"].get<std::string>().c_str(), floor["count"].get<long>(),
              100.0 * floor["rate_of_free"].get<double>());
  const json& fd = c["free_pair_distance_m"];
  const json& nm = c["needed_margin_of_colliding_m"];
  std::printf(
      "  free pairs' distance, m: 1 %% below %.2e, 2 %% below %.2e, 5 %% below %.2e, 10 %% below "
      "%.2e, 50 %% below %.2e\n",
      fd["p01"].get<double>(), fd["p02"].get<double>(), fd["p05"].get<double>(),
      fd["p10"].get<double>(), fd["p50"].get<double>());
  std::printf(
      "  margin colliding pairs need (eq. 4-5), m: p50 %.2e  p90 %.2e  p99 %.2e  p99.9 %.2e  max "
      "%.2e\n",
      nm["p50"].get<double>(), nm["p90"].get<double>(), nm["p99"].get<double>(),
      nm["p999"].get<double>(), nm["max"].get<double>());
  std::printf("  colliding pairs that need more margin than the 2 %% distance: %ld of %ld\n",
              c["colliding_needing_more_than_p02_distance"].get<long>(), nm["count"].get<long>());
}

// Where pierce errs on the cell: the pair classes of its false configurations, its confusion per
// pair of parts, and the pair classes it errs on most.
void printPierceErrors(const json& c) {
  std::printf("  pierce's false configurations: the pair classes it reports there (contacts):\n");
  int listed = 0;
  for (const json& k : c["collides_q"]["pierce"]["false_configurations_by_pair_class"]) {
    if (++listed > 8) break;
    std::printf("    %-40s %6ld\n", k["pair_class"].get<std::string>().c_str(),
                k["false_contacts"].get<long>());
  }
  const json& pp = c["pierce"]["parts"];
  std::printf(
      "  pierce per pair of parts (eq. 2): missed %ld, false %ld (%.2f %% of %ld free), of %ld "
      "colliding\n",
      pp["missed"].get<long>(), pp["false_alarms"].get<long>(),
      100.0 * pp["false_alarm_rate_of_free"].get<double>(),
      pp["false_alarms"].get<long>() + pp["free_and_clear"].get<long>(),
      pp["missed"].get<long>() + pp["collide_and_reported"].get<long>());
  const json& pa = c["pierce"]["parts_all_checked"];
  std::printf(
      "  pierce per pair of parts, of all %d pairs checked per configuration: missed %ld, false "
      "%ld (%.2f %% of %ld free)\n",
      c["pair_of_parts_checked_per_configuration"].get<int>(), pa["missed"].get<long>(),
      pa["false_alarms"].get<long>(), 100.0 * pa["false_alarm_rate_of_free"].get<double>(),
      pa["false_alarms"].get<long>() + pa["free_and_clear"].get<long>());
  int part_rows = 0;
  for (const json& k : c["pierce"]["parts_by_pair_class"]) {
    if (++part_rows > 12) break;
    std::printf("    %-40s eps_d %.4f m  missed %5ld  false %6ld of %7ld free (%.1f %%)\n",
                k["pair_class"].get<std::string>().c_str(), k["eps_d_m"].get<double>(),
                k["missed"].get<long>(), k["false_alarms"].get<long>(),
                k["false_alarms"].get<long>() + k["free_and_clear"].get<long>(),
                100.0 * k["false_alarm_rate_of_free"].get<double>());
  }
  std::printf("  pierce errs on these pair classes (missed / false of free):\n");
  int shown = 0;
  for (const json& k : c["pierce"]["by_pair_class"]) {
    if (++shown > 12) break;
    std::printf("    %-40s missed %5ld  false %6ld of %7ld free (%.1f %%)\n",
                k["pair_class"].get<std::string>().c_str(), k["missed"].get<long>(),
                k["false_alarms"].get<long>(),
                k["false_alarms"].get<long>() + k["free_and_clear"].get<long>(),
                100.0 * k["false_alarm_rate_of_free"].get<double>());
  }
}

void runBench(const BenchArgs& args) {
  const json out = bench::runCollideBench(args.bench);
  if (args.json) {
    std::cout << out.dump(2) << "\n";
    return;
  }
  printWorkloads(out);
  if (!args.bench.cell_only) {
    std::printf("random eps_d = %.3f x smaller radius\n",
                out["random_pairs"]["eps_d"]["kappa"].get<double>());
  }
  const json& c = out["cell"];
  printCell(c);
  printPierceErrors(c);
}

}  // namespace

void addCollideBenchCommand(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "collide-bench",
      "Pierce-point, hybrid and exact collision checks: confusion against exact, ns per pair");
  cmd->add_option("--scenario", args->bench.scenario, "Scenario whose cell is checked")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  cmd->add_flag("--cell-only", args->bench.cell_only, "Leave out the random pairs");
  cmd->add_option("--eps-per", args->bench.eps_per,
                  "Calibrate eps_d per pair of parts (bodies) or of members: part|member")
      ->capture_default_str();
  cmd->add_option("--miss", args->bench.miss,
                  "eps_d misses no colliding pair of parts (any member pair reported, eq. 2) or "
                  "no colliding pair of members: parts|members")
      ->capture_default_str();
  cmd->add_option("--split-aspect", args->bench.cell.split_aspect,
                  "Robot and part pieces split to this aspect (0: as given)")
      ->capture_default_str();
  cmd->add_option("--die-max-edge", args->bench.cell.die_max_edge_m,
                  "Die triangles halved until no edge is longer (m)")
      ->capture_default_str();
  cmd->add_option("--die-depth", args->bench.cell.die_shell_depth_m,
                  "Depth of the die's prisms into its solid (m; 0: flat triangles)")
      ->capture_default_str();
  cmd->callback([args] { runBench(*args); });
}

}  // namespace props
