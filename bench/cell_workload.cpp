#include "bench/cell_workload.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "bench/cell_pairs.h"
#include "bench/cell_queries.h"
#include "twin/cad/die_model.h"
#include "twin/collision/pierce_calibration.h"
#include "twin/scenario/scenario_loader.h"
#include "twin/urdf/urdf_loader.h"

namespace props::bench {
namespace {

constexpr int kCalibrationConfigs = 40000;
constexpr int kScoredConfigs = 20000;

json epsReport(bool eps_per_part, bool miss_parts, const PierceCalibration& calibrated,
               const json& eps_table) {
  return {{"per", eps_per_part ? "pair of parts" : "pair of members"},
          {"misses_none_of", miss_parts ? "pairs of parts" : "pairs of members"},
          {"rule", std::string("per pair of ") +
                       (eps_per_part ? "parts (robot body x part, die or robot body)"
                                     : "members (robot piece x part piece, die or piece)") +
                       ": 1.5 x the largest margin a colliding calibration pair needed "
                       "(where a pair never collided, the largest against the same kind of "
                       "body: robot, part or die)"},
          {"largest_needed_m", calibrated.largest_needed_m},
          {"pairs", eps_table}};
}

// The pair classes where pierce errs, worst first.
json errsByClass(const CellPairScores& s) {
  json by_class = json::array();
  for (const auto& [name, conf] : worstFirst(s.pierce_by_class)) {
    if (conf.fn + conf.fp == 0) continue;
    json k = conf.toJson();
    k["pair_class"] = name;
    by_class.push_back(k);
  }
  return by_class;
}

// The same per pair of parts, first of those with broad-phase candidates, then of every pair
// the query checks (each robot body against each cell part, the die unless the body is the
// tool tip, and each other body with a checked pair of pieces): a pair with no candidate is
// apart by its boxes, free and so reported by every method.
void partsReport(const CellCollision& cell, const CellPairScores& s,
                 const PierceCalibration& calibrated, const std::map<std::string, double>& eps_of,
                 json& j) {
  const int pieces = static_cast<int>(cell.robotPieces().size());
  std::set<std::string> checked;
  for (int r = 0; r < pieces; ++r) {
    for (int k = 0; k < cell.staticPieceCount(); ++k)
      checked.insert(cell.partPair({r, CellBody::kPart, k}));
    if (cell.dieTriangleCount() > 0 && !cell.robotPieces()[r].tool_tip)
      checked.insert(cell.partPair({r, CellBody::kDie, 0}));
  }
  for (const auto& [a, b] : cell.selfPairs())
    checked.insert(cell.partPair({a, CellBody::kRobot, b}));
  const Confusion& parts = s.pierce_parts;
  Confusion all_parts = parts;
  all_parts.tn += static_cast<long>(checked.size()) * kScoredConfigs -
                  (parts.tp + parts.fn + parts.fp + parts.tn);
  j["pair_of_parts_checked_per_configuration"] = checked.size();
  j["pierce"]["parts"] = parts.toJson();
  j["pierce"]["parts_all_checked"] = all_parts.toJson();
  json parts_by_class = json::array();
  for (const auto& [name, conf] : worstFirst(s.pierce_parts_by_class)) {
    json k = conf.toJson();
    k["pair_class"] = name;
    // A pair never seen colliding in calibration: the largest against its kind of body.
    k["eps_d_m"] =
        eps_of.count(name) ? eps_of.at(name) : calibrated.unseen_eps_d_m[s.part_kind.at(name)];
    k["seen_colliding_in_calibration"] = eps_of.count(name) > 0;
    k["needed_margin_m"] =
        quantiles(s.part_needed.count(name) ? s.part_needed.at(name) : std::vector<double>{});
    k["free_distance_m"] =
        quantiles(s.part_free_dist.count(name) ? s.part_free_dist.at(name) : std::vector<double>{});
    parts_by_class.push_back(k);
  }
  j["pierce"]["parts_by_pair_class"] = parts_by_class;
}

// What a margin costs and what it must cover, on the scored pairs: the distance below which
// 1, 2, 5 ... % of the free pairs lie, and the margins the colliding pairs need (eq. 4-5).
void marginReport(CellPairScores& s, json& j) {
  const long free_pairs = s.pierce.confusion.fp + s.pierce.confusion.tn;
  std::vector<double>& free_dist = s.free_dist;
  std::sort(free_dist.begin(), free_dist.end());
  auto below = [&](double p) {
    if (free_dist.empty()) return 0.0;
    return free_dist[static_cast<std::size_t>(p * static_cast<double>(free_dist.size() - 1))];
  };
  j["free_pair_distance_m"] = {{"p01", below(0.01)}, {"p02", below(0.02)}, {"p05", below(0.05)},
                               {"p10", below(0.10)}, {"p35", below(0.35)}, {"p50", below(0.50)}};
  j["needed_margin_of_colliding_m"] = quantiles(s.needed_scored);
  // A margin no larger than the distance of the nearest 2 % of free pairs would miss these.
  j["colliding_needing_more_than_p02_distance"] = std::count_if(
      s.needed_scored.begin(), s.needed_scored.end(), [&](double m) { return m > below(0.02); });
  j["pierce"]["free_pairs_within_eps_d"] = {
      {"count", s.free_within_eps},
      {"rate_of_free", free_pairs ? double(s.free_within_eps) / double(free_pairs) : 0.0}};
}

}  // namespace

json cellWorkload(const std::string& scenario_file, const CellCollisionOptions& options,
                  bool eps_per_part, bool miss_parts) {
  const Scenario scenario = loadScenario(scenario_file);
  const RobotModel robot =
      loadUrdfRobot(scenario.cell.robot.urdf_file, scenarioUrdfOptions(scenario));
  // The die: its CAD file through the CAD adapter, its mesh moved into the cell by X_WD.
  CadImportOptions import;
  import.unit_if_unstated = scenario.cell.die.unit;
  const DieModel die = importDie(scenario.cell.die.cad_file, import);
  const TriangleMesh die_W = transformedMesh(die.mesh, scenario.cell.die.X_WD);
  CellCollision cell(robot, scenario.cell, die_W, options);
  std::mt19937_64 rng(1213);
  const KinematicChain& chain = robot.chain;
  auto randomQ = [&] { return randomConfiguration(chain, rng); };
  // Calibration of eps_d per pair of parts (robot body x part, x die, x robot body), or per pair
  // of their members (robot piece x part piece, x die, x robot piece).
  std::vector<Eigen::VectorXd> calibration;
  for (int i = 0; i < kCalibrationConfigs; ++i) calibration.push_back(randomQ());
  PierceCalibrationOptions calibrate;
  calibrate.miss_parts = miss_parts;
  calibrate.per_part_pair = eps_per_part;
  calibrate.safety = kSafety;
  const PierceCalibration calibrated = calibratePierce(cell, calibration, calibrate);
  std::map<std::string, double> eps_of;
  json eps_table = json::array();
  for (const PierceCalibration::Entry& e : calibrated.entries) {
    eps_of[e.pair] = e.eps_d_m;
    eps_table.push_back({{"pair", e.pair},
                         {"eps_d_m", e.eps_d_m},
                         {"needed_m", e.needed_m},
                         {"colliding_in_calibration", e.colliding}});
  }
  auto data = cell.makeData();
  // Scoring: pairs (posed copies, a chunk of configurations at a time) and whole queries.
  std::vector<Eigen::VectorXd> configs;
  for (int i = 0; i < kScoredConfigs; ++i) configs.push_back(randomQ());
  CellPairScores s = scoreCellPairs(cell, *data, configs);
  const CellQueries queries = scoreQueries(cell, *data, configs);
  json j;
  j["scenario"] = scenario_file;
  j["die"] = scenario.cell.die.cad_file;
  j["geometry"] = {{"split_aspect", options.split_aspect},
                   {"die_max_edge_m", options.die_max_edge_m},
                   {"die_shell_depth_m", options.die_shell_depth_m},
                   {"die_solid", cell.dieIsSolid()}};
  j["robot_pieces"] = static_cast<int>(cell.robotPieces().size());
  j["static_pieces"] = cell.staticPieceCount();
  j["die_triangles"] = cell.dieTriangleCount();
  j["self_pairs"] = cell.selfPairCount();
  j["self_pairs_always_colliding"] = static_cast<int>(cell.ignoredSelfPairs().size());
  j["configurations_calibration"] = kCalibrationConfigs;
  j["configurations_scored"] = kScoredConfigs;
  j["configurations_colliding"] = queries.colliding;
  j["pairs_scored"] = s.pierce.pairs;
  j["eps_d"] = epsReport(eps_per_part, miss_parts, calibrated, eps_table);
  j["near_miss_error_m"] = quantiles(s.error_m);
  j["pierce"] = s.pierce.toJson();
  j["pierce"]["by_other_body"] = {{"robot", s.pierce_by_kind[0].toJson()},
                                  {"part", s.pierce_by_kind[1].toJson()},
                                  {"die", s.pierce_by_kind[2].toJson()}};
  j["pierce"]["by_pair_class"] = errsByClass(s);
  partsReport(cell, s, calibrated, eps_of, j);
  marginReport(s, j);
  j["hybrid"] = s.hybrid.toJson();
  j["exact"] = s.exact.toJson();
  j["collides_q"] = queries.report;
  return j;
}

}  // namespace props::bench
