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

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <set>

#include <nlohmann/json.hpp>

#include "twin/app/commands.h"
#include "twin/pipeline/robot_options.h"
#include "twin/cad/die_model.h"
#include "twin/collision/cell_collision.h"
#include "twin/collision/pierce_calibration.h"
#include "twin/core/error.h"
#include "twin/scenario/scenario_loader.h"

namespace props {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr int kPool = 400;  // random polytopes
constexpr int kCalibrationPairs = 20000;
constexpr int kScoredPairs = 100000;
constexpr int kCalibrationConfigs = 40000;
constexpr int kScoredConfigs = 20000;
constexpr int kChunk = 5000;     // pairs (or configurations) posed at a time
constexpr double kSafety = 1.5;  // eps_d = 1.5 x the largest margin a calibration pair needed

struct BenchArgs {
  std::string scenario = "scenarios/default.yaml";
  bool json = false;
  bool cell_only = false;
  std::string eps_per = "part";  // eps_d per pair of parts (bodies) or of their members
  // What eps_d must not miss: a colliding pair of parts (reported when any of its member pairs
  // is, eq. 2) or every colliding pair of members.
  std::string miss = "parts";
  CellCollisionOptions cell;  // the cell's geometry, the same for every method
};

// A posed copy of a polytope, so that timing loops read prepared data only.
struct Posed {
  std::vector<Plane> planes;
  std::vector<Vec3> vertices;
  ConvexView view;
};

Posed pose(const ConvexView& v_L, const Iso3& X) {
  Posed p;
  for (int j = 0; j < v_L.plane_count + v_L.bevel_count; ++j) {
    const Vec3 n = X.linear() * v_L.planes[j].n;
    p.planes.push_back({n, v_L.planes[j].d + n.dot(X.translation())});
  }
  for (int i = 0; i < v_L.vertex_count; ++i) p.vertices.push_back(X * v_L.vertices[i]);
  p.view = v_L;
  p.view.planes = p.planes.data();
  p.view.vertices = p.vertices.data();
  p.view.centroid = X * v_L.centroid;
  return p;
}

struct BenchPair {
  ConvexView a, b;
  const ExactShape* sa = nullptr;
  const ExactShape* sb = nullptr;
  Iso3 X_WA = Iso3::Identity(), X_WB = Iso3::Identity();
  double eps = 0.0;
};

struct Confusion {
  long tp = 0, fn = 0, fp = 0, tn = 0;
  void add(bool got, bool truth) { (truth ? (got ? tp : fn) : (got ? fp : tn))++; }
  json toJson() const {
    const long negatives = fp + tn, total = tp + fn + fp + tn;
    return {{"collide_and_reported", tp},
            {"missed", fn},
            {"false_alarms", fp},
            {"free_and_clear", tn},
            {"false_alarm_rate_of_free", negatives ? double(fp) / double(negatives) : 0.0},
            {"false_alarm_rate_of_all", total ? double(fp) / double(total) : 0.0}};
  }
};

// Pair classes and their confusion, most errors (missed and false) first.
std::vector<std::pair<std::string, Confusion>> worstFirst(
    const std::map<std::string, Confusion>& by_class) {
  std::vector<std::pair<std::string, Confusion>> out(by_class.begin(), by_class.end());
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.second.fn + a.second.fp > b.second.fn + b.second.fp;
  });
  return out;
}

struct MethodScore {
  Confusion confusion;
  double ns = 0.0;
  long pairs = 0;
  double nsPerPair() const { return pairs ? ns / double(pairs) : 0.0; }
};

// Times one method over prepared pairs, best of three, and scores it against `truth`.
void score(const std::vector<BenchPair>& pairs, CollisionMethod method,
           const std::vector<char>& truth, MethodScore& s, std::vector<char>* verdicts = nullptr) {
  std::vector<char> got(pairs.size());
  double best = 1e300;
  for (int rep = 0; rep < 3; ++rep) {
    const auto t0 = Clock::now();
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const BenchPair& p = pairs[i];
      got[i] = membersCollide(p.a, *p.sa, p.X_WA, p.b, *p.sb, p.X_WB, method, p.eps);
    }
    best = std::min(best, std::chrono::duration<double, std::nano>(Clock::now() - t0).count());
  }
  s.ns += best;
  s.pairs += static_cast<long>(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) s.confusion.add(got[i], truth[i]);
  if (verdicts) *verdicts = std::move(got);
}

json quantiles(std::vector<double> v) {
  if (v.empty()) return json::object();
  std::sort(v.begin(), v.end());
  auto q = [&](double p) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(p * double(v.size() - 1) + 0.5))];
  };
  return {{"count", v.size()}, {"min", v.front()}, {"p02", q(0.02)},
          {"p10", q(0.1)},     {"p50", q(0.5)},    {"p90", q(0.9)},
          {"p99", q(0.99)},    {"p999", q(0.999)}, {"max", v.back()}};
}

// Tangent planes of an ellipsoid of semi-axes (size, size / a2, size / a3), a in [1, 5].
ConvexPolyhedron randomPolytope(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), aspect(1.0, 5.0);
  const double size = 0.05 * std::pow(10.0, std::uniform_real_distribution<double>(0, 1)(rng));
  const Vec3 axes(size, size / aspect(rng), size / aspect(rng));
  const int count = 8 + static_cast<int>(rng() % 33);
  std::vector<Plane> planes;
  for (int i = 0; i < count; ++i) {
    Vec3 d = i < 6 ? Vec3((i % 2 ? -1.0 : 1.0) * Vec3::Unit(i / 2)) : Vec3(u(rng), u(rng), u(rng));
    d.normalize();
    // The ellipsoid's point in direction d and its tangent plane there.
    const Vec3 p = d / d.cwiseQuotient(axes).norm();
    const Vec3 n = p.cwiseQuotient(axes.cwiseProduct(axes)).normalized();
    planes.push_back({n, n.dot(p)});
  }
  const ConvexPolyhedron O = ConvexPolyhedron::fromPlanes(planes);
  Iso3 X = poseFromXyzRpy(Vec3::Zero(), Vec3(M_PI * u(rng), M_PI * u(rng), M_PI * u(rng)));
  X.translation() = -(X.linear() * O.centroid());  // centroid at the origin
  return O.transformed(X);
}

struct PoolItem {
  ConvexPolyhedron O;
  ConvexView view;
  ExactShape exact;
};

json randomWorkload() {
  std::mt19937_64 rng(20261213);
  std::vector<PoolItem> pool;
  pool.reserve(kPool);
  for (int i = 0; i < kPool; ++i) {
    ConvexPolyhedron O = randomPolytope(rng);
    ExactShape s(O);
    pool.push_back({std::move(O), ConvexView{}, std::move(s)});
    pool.back().view = viewOf(pool.back().O);
  }
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  const Iso3 I = Iso3::Identity();
  // A pair: a at the origin, b moved along a random direction to touching, then offset.
  auto makePair = [&](int& ia, int& ib, Iso3& X_B) {
    ia = static_cast<int>(rng() % kPool);
    ib = static_cast<int>(rng() % kPool);
    const Vec3 dir = Vec3(u(rng), u(rng), u(rng)).normalized();
    const double ra = pool[ia].view.radius, rb = pool[ib].view.radius;
    double t = ra + rb + 1e-3;
    X_B = Iso3::Identity();
    for (int k = 0; k < 40; ++k) {  // conservative advancement to contact
      X_B.translation() = t * dir;
      const double d = bulletDistance(pool[ia].exact, I, pool[ib].exact, X_B);
      if (!(d > 1e-6)) break;
      t -= d;
    }
    const double r = std::min(ra, rb);
    t += unit(rng) < 0.6 ? 0.02 * r * u(rng) : r * (0.5 * unit(rng) - 0.5 * unit(rng));
    X_B.translation() = t * dir;
  };
  // Calibration: the margin each colliding pair needs, relative to the smaller radius.
  std::vector<double> needed;
  for (int k = 0; k < kCalibrationPairs; ++k) {
    int ia, ib;
    Iso3 X_B;
    makePair(ia, ib, X_B);
    if (!exactWithin(pool[ia].exact, I, pool[ib].exact, X_B)) continue;
    const Posed b = pose(pool[ib].view, X_B);
    needed.push_back(pierceNeededMargin(pool[ia].view, b.view) /
                     std::min(pool[ia].view.radius, pool[ib].view.radius));
  }
  const double kappa = kSafety * *std::max_element(needed.begin(), needed.end());
  // Scoring, a chunk at a time.
  MethodScore pierce, hybrid, exact;
  std::vector<double> error_m, error_rel;
  for (int done = 0; done < kScoredPairs; done += kChunk) {
    std::vector<Posed> posed;
    posed.reserve(kChunk);
    std::vector<BenchPair> pairs;
    std::vector<char> truth;
    for (int k = 0; k < kChunk; ++k) {
      int ia, ib;
      Iso3 X_B;
      makePair(ia, ib, X_B);
      posed.push_back(pose(pool[ib].view, X_B));
      BenchPair p;
      p.a = pool[ia].view;
      p.b = posed.back().view;
      p.sa = &pool[ia].exact;
      p.sb = &pool[ib].exact;
      p.X_WB = X_B;
      const double r = std::min(pool[ia].view.radius, pool[ib].view.radius);
      p.eps = kappa * r;
      pairs.push_back(p);
      truth.push_back(exactWithin(*p.sa, I, *p.sb, X_B));
      // Eq. 3 for pairs near contact: the pierce points' gap less the true distance.
      const double dist = std::max(0.0, bulletDistance(*p.sa, I, *p.sb, X_B));
      if (dist <= 0.05 * r) {
        const double e = piercePoints(p.a, p.b).gap() - (truth.back() ? 0.0 : dist);
        error_m.push_back(e);
        error_rel.push_back(e / r);
      }
    }
    score(pairs, CollisionMethod::kPierce, truth, pierce);
    score(pairs, CollisionMethod::kHybrid, truth, hybrid);
    score(pairs, CollisionMethod::kExact, truth, exact);
  }
  json j;
  j["pairs_scored"] = kScoredPairs;
  j["pairs_calibration"] = kCalibrationPairs;
  j["eps_d"] = {{"rule", "eps_d = kappa x the smaller part's bounding radius"},
                {"kappa", kappa},
                {"needed_margin_relative", quantiles(needed)}};
  j["near_miss_error_m"] = quantiles(error_m);
  j["near_miss_error_relative"] = quantiles(error_rel);
  auto method = [&](const MethodScore& s) {
    return json{{"confusion", s.confusion.toJson()}, {"ns_per_pair", s.nsPerPair()}};
  };
  j["pierce"] = method(pierce);
  j["hybrid"] = method(hybrid);
  j["exact"] = method(exact);
  return j;
}

json cellWorkload(const std::string& scenario_file, const CellCollisionOptions& options,
                  bool eps_per_part, bool miss_parts) {
  const Scenario scenario = loadScenario(scenario_file);
  const RobotModel robot =
      loadUrdfRobot(scenario.cell.robot.urdf_file, scenarioRobotOptions(scenario));
  // The die: its CAD file through the CAD adapter, its mesh moved into the cell by X_WD.
  CadImportOptions import;
  import.unit_if_unstated = scenario.cell.die.unit;
  const DieModel die = importDie(scenario.cell.die.cad_file, import);
  TriangleMesh die_W = die.mesh;
  for (Vec3& v : die_W.vertices) v = scenario.cell.die.X_WD * v;
  CellCollision cell(robot, scenario.cell, die_W, options);
  std::mt19937_64 rng(1213);
  const KinematicChain& chain = robot.chain;
  auto randomQ = [&] {
    Eigen::VectorXd q(chain.dof());
    for (int k = 0; k < chain.dof(); ++k) {
      const JointLimits& lim = chain.joints[k].limits;
      const double lo = lim.bounded ? lim.lower : -M_PI, hi = lim.bounded ? lim.upper : M_PI;
      q[k] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    return q;
  };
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
  std::vector<CellCollision::Candidate> cands;
  auto data = cell.makeData();
  const int pieces = static_cast<int>(cell.robotPieces().size());
  // Scoring: pairs (posed copies, a chunk of configurations at a time) and whole queries.
  std::vector<Eigen::VectorXd> configs;
  for (int i = 0; i < kScoredConfigs; ++i) configs.push_back(randomQ());
  MethodScore pierce, hybrid, exact;
  std::vector<double> error_m;
  Confusion pierce_by_kind[3];
  std::map<std::string, Confusion> pierce_by_class;
  Confusion pierce_parts;  // pairs of parts per configuration
  std::map<std::string, std::vector<double>> part_needed, part_free_dist;
  std::map<std::string, Confusion> pierce_parts_by_class;
  std::map<std::string, int> part_kind;  // the other body's kind (CellBody)
  long free_within_eps = 0;
  std::vector<double> free_dist, needed_scored;  // free pairs' distances; colliding pairs' margins
  for (int done = 0; done < kScoredConfigs; done += kChunk / 5) {
    std::vector<Posed> posed;
    std::vector<BenchPair> pairs;
    std::vector<char> truth, verdicts;
    std::vector<int> kinds, config_of;
    std::vector<double> dist_of, needed_of;
    std::vector<std::string> classes;
    posed.reserve(2 * 64 * (kChunk / 5));
    for (int i = done; i < std::min(kScoredConfigs, done + kChunk / 5); ++i) {
      cell.candidates(configs[i], *data, cands);
      for (const auto& c : cands) {
        config_of.push_back(i);
        BenchPair p;
        posed.push_back(pose(c.view_a, Iso3::Identity()));
        p.a = posed.back().view;
        if (c.pair.other_kind == CellBody::kRobot) {
          posed.push_back(pose(c.view_b, Iso3::Identity()));
          p.b = posed.back().view;
        } else {
          p.b = c.view_b;  // static: stays valid
        }
        p.sa = c.shape_a;
        p.sb = c.shape_b;
        p.X_WA = c.X_WA;
        p.X_WB = c.X_WB;
        p.eps = cell.pierceMargin(c.pair.robot_piece, c.pair.other_kind, c.pair.other);
        pairs.push_back(p);
        kinds.push_back(static_cast<int>(c.pair.other_kind));
        classes.push_back(cell.partPair(c.pair));
        truth.push_back(exactWithin(*p.sa, p.X_WA, *p.sb, p.X_WB));
        const double dist = std::max(0.0, bulletDistance(*p.sa, p.X_WA, *p.sb, p.X_WB));
        // A free pair closer than its eps_d: any test with that margin may call it colliding.
        free_within_eps += !truth.back() && dist <= p.eps;
        dist_of.push_back(dist);
        needed_of.push_back(pierceNeededMargin(p.a, p.b));
        if (truth.back()) {
          needed_scored.push_back(pierceNeededMargin(p.a, p.b));
        } else {
          free_dist.push_back(dist);
        }
        if (dist <= 0.01)
          error_m.push_back(piercePoints(p.a, p.b).gap() - (truth.back() ? 0.0 : dist));
      }
    }
    score(pairs, CollisionMethod::kPierce, truth, pierce, &verdicts);
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      pierce_by_kind[kinds[i]].add(verdicts[i], truth[i]);
      pierce_by_class[classes[i]].add(verdicts[i], truth[i]);
    }
    // Pairs of parts (eq. 2): a robot body and a part, the die or another body collide when any
    // of their candidate member pairs does; pierce reports them when it reports any.
    for (std::size_t i = 0; i < pairs.size();) {
      struct PartPair {
        bool truth = false, pierce = false;
        double dist = 1e300, needed = 1e300;
        int kind = 0;
      };
      std::map<std::string, PartPair> parts;
      std::size_t k = i;
      for (; k < pairs.size() && config_of[k] == config_of[i]; ++k) {
        PartPair& pp = parts[classes[k]];
        pp.truth = pp.truth || truth[k];
        pp.pierce = pp.pierce || verdicts[k];
        pp.dist = std::min(pp.dist, dist_of[k]);
        pp.needed = std::min(pp.needed, needed_of[k]);
        pp.kind = kinds[k];
      }
      for (const auto& [name, pp] : parts) {
        pierce_parts.add(pp.pierce, pp.truth);
        pierce_parts_by_class[name].add(pp.pierce, pp.truth);
        part_kind[name] = pp.kind;
        (pp.truth ? part_needed[name] : part_free_dist[name])
            .push_back(pp.truth ? pp.needed : pp.dist);
      }
      i = k;
    }
    score(pairs, CollisionMethod::kHybrid, truth, hybrid);
    score(pairs, CollisionMethod::kExact, truth, exact);
  }
  // Whole queries: collides(q) per method over the same configurations, best of three.
  json queries;
  std::vector<CellContact> contacts;
  std::vector<char> in_collision(configs.size());
  long colliding = 0, inside_configs = 0, inside_only_configs = 0, inside_contacts = 0;
  data->inside_tests = 0;
  // Per method, the pair classes reported in the configurations it wrongly calls colliding.
  std::map<std::string, std::map<std::string, long>> false_config_classes;
  for (CollisionMethod m :
       {CollisionMethod::kExact, CollisionMethod::kHybrid, CollisionMethod::kPierce}) {
    cell.setMethod(m);
    double best = 1e300;
    Confusion conf;
    for (int rep = 0; rep < 3; ++rep) {
      const auto t0 = Clock::now();
      for (std::size_t i = 0; i < configs.size(); ++i) {
        const bool hit = cell.collides(configs[i], *data, contacts);
        if (rep == 0 && m == CollisionMethod::kExact) {
          in_collision[i] = hit;
          // Pieces found wholly inside the die's solid (by the point-in-solid test).
          const long inside = std::count_if(contacts.begin(), contacts.end(), [](const auto& k) {
            return k.other_kind == CellBody::kDie && k.other == kInsideDie;
          });
          inside_contacts += inside;
          inside_configs += inside > 0;
          inside_only_configs += inside > 0 && inside == static_cast<long>(contacts.size());
        }
        if (rep == 0) conf.add(hit, in_collision[i]);
        if (rep == 0 && hit && !in_collision[i]) {
          for (const CellContact& k : contacts)
            ++false_config_classes[toString(m)][cell.partPair(k)];
        }
      }
      best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
    }
    if (m == CollisionMethod::kExact) {
      colliding = std::count(in_collision.begin(), in_collision.end(), 1);
      // Counted over the three timed repetitions.
      queries["inside_die"] = {{"point_in_solid_tests", data->inside_tests / 3},
                               {"contacts", inside_contacts},
                               {"configurations", inside_configs},
                               {"configurations_with_no_other_contact", inside_only_configs}};
    }
    std::vector<std::pair<std::string, long>> worst(false_config_classes[toString(m)].begin(),
                                                    false_config_classes[toString(m)].end());
    std::sort(worst.begin(), worst.end(),
              [](const auto& a, const auto& b) { return a.second > b.second; });
    json false_classes = json::array();
    for (const auto& [name, count] : worst) {
      false_classes.push_back({{"pair_class", name}, {"false_contacts", count}});
    }
    queries[toString(m)] = {{"false_configurations_by_pair_class", false_classes},
                            {"configs_per_s", double(configs.size()) / best},
                            {"us_per_config", 1e6 * best / double(configs.size())},
                            {"configurations", conf.toJson()}};
  }
  json j;
  j["scenario"] = scenario_file;
  j["die"] = scenario.cell.die.cad_file;
  j["geometry"] = {{"split_aspect", options.split_aspect},
                   {"die_max_edge_m", options.die_max_edge_m},
                   {"die_shell_depth_m", options.die_shell_depth_m},
                   {"die_solid", cell.dieIsSolid()}};
  j["robot_pieces"] = pieces;
  j["static_pieces"] = cell.staticPieceCount();
  j["die_triangles"] = cell.dieTriangleCount();
  j["self_pairs"] = cell.selfPairCount();
  j["self_pairs_always_colliding"] = static_cast<int>(cell.ignoredSelfPairs().size());
  j["configurations_calibration"] = kCalibrationConfigs;
  j["configurations_scored"] = kScoredConfigs;
  j["configurations_colliding"] = colliding;
  j["pairs_scored"] = pierce.pairs;
  j["eps_d"] = {{"per", eps_per_part ? "pair of parts" : "pair of members"},
                {"misses_none_of", miss_parts ? "pairs of parts" : "pairs of members"},
                {"rule", std::string("per pair of ") +
                             (eps_per_part ? "parts (robot body x part, die or robot body)"
                                           : "members (robot piece x part piece, die or piece)") +
                             ": 1.5 x the largest margin a colliding calibration pair needed "
                             "(where a pair never collided, the largest against the same kind of "
                             "body: robot, part or die)"},
                {"largest_needed_m", calibrated.largest_needed_m},
                {"pairs", eps_table}};
  j["near_miss_error_m"] = quantiles(error_m);
  auto method = [&](const MethodScore& s) {
    return json{{"confusion", s.confusion.toJson()}, {"ns_per_pair", s.nsPerPair()}};
  };
  j["pierce"] = method(pierce);
  j["pierce"]["by_other_body"] = {{"robot", pierce_by_kind[0].toJson()},
                                  {"part", pierce_by_kind[1].toJson()},
                                  {"die", pierce_by_kind[2].toJson()}};
  // The pair classes where pierce errs, worst first.
  json by_class = json::array();
  for (const auto& [name, conf] : worstFirst(pierce_by_class)) {
    if (conf.fn + conf.fp == 0) continue;
    json k = conf.toJson();
    k["pair_class"] = name;
    by_class.push_back(k);
  }
  j["pierce"]["by_pair_class"] = by_class;
  // The same per pair of parts, first of those with broad-phase candidates, then of every pair
  // the query checks (each robot body against each cell part, the die unless the body is the
  // tool tip, and each other body with a checked pair of pieces): a pair with no candidate is
  // apart by its boxes, free and so reported by every method.
  std::set<std::string> checked;
  for (int r = 0; r < pieces; ++r) {
    for (int s = 0; s < cell.staticPieceCount(); ++s)
      checked.insert(cell.partPair({r, CellBody::kPart, s}));
    if (cell.dieTriangleCount() > 0 && !cell.robotPieces()[r].tool_tip)
      checked.insert(cell.partPair({r, CellBody::kDie, 0}));
  }
  for (const auto& [a, b] : cell.selfPairs())
    checked.insert(cell.partPair({a, CellBody::kRobot, b}));
  Confusion all_parts = pierce_parts;
  all_parts.tn += static_cast<long>(checked.size()) * kScoredConfigs -
                  (pierce_parts.tp + pierce_parts.fn + pierce_parts.fp + pierce_parts.tn);
  j["pair_of_parts_checked_per_configuration"] = checked.size();
  j["pierce"]["parts"] = pierce_parts.toJson();
  j["pierce"]["parts_all_checked"] = all_parts.toJson();
  json parts_by_class = json::array();
  for (const auto& [name, conf] : worstFirst(pierce_parts_by_class)) {
    json k = conf.toJson();
    k["pair_class"] = name;
    // A pair never seen colliding in calibration: the largest against its kind of body.
    k["eps_d_m"] =
        eps_of.count(name) ? eps_of.at(name) : calibrated.unseen_eps_d_m[part_kind.at(name)];
    k["seen_colliding_in_calibration"] = eps_of.count(name) > 0;
    k["needed_margin_m"] = quantiles(part_needed[name]);
    k["free_distance_m"] = quantiles(part_free_dist[name]);
    parts_by_class.push_back(k);
  }
  j["pierce"]["parts_by_pair_class"] = parts_by_class;
  const long free_pairs = pierce.confusion.fp + pierce.confusion.tn;
  // What a margin costs and what it must cover, on the scored pairs: the distance below which
  // 1, 2, 5 ... % of the free pairs lie, and the margins the colliding pairs need (eq. 4-5).
  std::sort(free_dist.begin(), free_dist.end());
  auto below = [&](double p) {
    if (free_dist.empty()) return 0.0;
    return free_dist[static_cast<std::size_t>(p * static_cast<double>(free_dist.size() - 1))];
  };
  j["free_pair_distance_m"] = {{"p01", below(0.01)}, {"p02", below(0.02)}, {"p05", below(0.05)},
                               {"p10", below(0.10)}, {"p35", below(0.35)}, {"p50", below(0.50)}};
  j["needed_margin_of_colliding_m"] = quantiles(needed_scored);
  // A margin no larger than the distance of the nearest 2 % of free pairs would miss these.
  j["colliding_needing_more_than_p02_distance"] = std::count_if(
      needed_scored.begin(), needed_scored.end(), [&](double m) { return m > below(0.02); });
  j["pierce"]["free_pairs_within_eps_d"] = {
      {"count", free_within_eps},
      {"rate_of_free", free_pairs ? double(free_within_eps) / double(free_pairs) : 0.0}};
  j["hybrid"] = method(hybrid);
  j["exact"] = method(exact);
  j["collides_q"] = queries;
  return j;
}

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

void runBench(const BenchArgs& args) {
  json out;
  if (!args.cell_only) out["random_pairs"] = randomWorkload();
  if (args.eps_per != "part" && args.eps_per != "member") {
    throw InputError("--eps-per: expected part or member, got '" + args.eps_per + "'");
  }
  if (args.miss != "parts" && args.miss != "members") {
    throw InputError("--miss: expected parts or members, got '" + args.miss + "'");
  }
  if (args.miss == "parts" && args.eps_per != "part") {
    throw InputError("--miss parts: eps_d must be per pair of parts (--eps-per part)");
  }
  out["cell"] =
      cellWorkload(args.scenario, args.cell, args.eps_per == "part", args.miss == "parts");
  if (args.json) {
    std::cout << out.dump(2) << "\n";
    return;
  }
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
  if (!args.cell_only) {
    std::printf("random eps_d = %.3f x smaller radius\n",
                out["random_pairs"]["eps_d"]["kappa"].get<double>());
  }
  const json& c = out["cell"];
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

}  // namespace

void addCollideBenchCommand(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "collide-bench",
      "Pierce-point, hybrid and exact collision checks: confusion against exact, ns per pair");
  cmd->add_option("--scenario", args->scenario, "Scenario whose cell is checked")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  cmd->add_flag("--cell-only", args->cell_only, "Leave out the random pairs");
  cmd->add_option("--eps-per", args->eps_per,
                  "Calibrate eps_d per pair of parts (bodies) or of members: part|member")
      ->capture_default_str();
  cmd->add_option("--miss", args->miss,
                  "eps_d misses no colliding pair of parts (any member pair reported, eq. 2) or "
                  "no colliding pair of members: parts|members")
      ->capture_default_str();
  cmd->add_option("--split-aspect", args->cell.split_aspect,
                  "Robot and part pieces split to this aspect (0: as given)")
      ->capture_default_str();
  cmd->add_option("--die-max-edge", args->cell.die_max_edge_m,
                  "Die triangles halved until no edge is longer (m)")
      ->capture_default_str();
  cmd->add_option("--die-depth", args->cell.die_shell_depth_m,
                  "Depth of the die's prisms into its solid (m; 0: flat triangles)")
      ->capture_default_str();
  cmd->callback([args] { runBench(*args); });
}

}  // namespace props
