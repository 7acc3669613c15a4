#include "bench/cell_queries.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <string>

namespace props::bench {
namespace {

// What the exact method found inside the die's solid, over the configurations.
struct InsideDie {
  long configs = 0, only_configs = 0, contacts = 0;
};

// One method over every configuration, best of three; the first repetition is scored (the exact
// method's answers, recorded in in_collision, are the truth) and its false configurations'
// contacts are counted by pair class. Returns the best time in seconds.
double timeQueries(CellCollision& cell, CellCollisionData& data,
                   const std::vector<Eigen::VectorXd>& configs, CollisionMethod m,
                   std::vector<char>& in_collision, InsideDie& in, Confusion& conf,
                   std::map<std::string, long>& false_classes) {
  using Clock = std::chrono::steady_clock;
  std::vector<CellContact> contacts;
  cell.setMethod(m);
  double best = 1e300;
  for (int rep = 0; rep < 3; ++rep) {
    const auto t0 = Clock::now();
    for (std::size_t i = 0; i < configs.size(); ++i) {
      const bool hit = cell.collides(configs[i], data, contacts);
      if (rep == 0 && m == CollisionMethod::kExact) {
        in_collision[i] = hit;
        // Pieces found wholly inside the die's solid (by the point-in-solid test).
        const long inside = std::count_if(contacts.begin(), contacts.end(), [](const auto& k) {
          return k.other_kind == CellBody::kDie && k.other == kInsideDie;
        });
        in.contacts += inside;
        in.configs += inside > 0;
        in.only_configs += inside > 0 && inside == static_cast<long>(contacts.size());
      }
      if (rep == 0) conf.add(hit, in_collision[i]);
      if (rep == 0 && hit && !in_collision[i]) {
        for (const CellContact& k : contacts) ++false_classes[cell.partPair(k)];
      }
    }
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return best;
}

}  // namespace

CellQueries scoreQueries(CellCollision& cell, CellCollisionData& data,
                         const std::vector<Eigen::VectorXd>& configs) {
  CellQueries out;
  json& queries = out.report;
  std::vector<char> in_collision(configs.size());
  InsideDie in;
  data.inside_tests = 0;
  // Per method, the pair classes reported in the configurations it wrongly calls colliding.
  std::map<std::string, std::map<std::string, long>> false_config_classes;
  for (CollisionMethod m :
       {CollisionMethod::kExact, CollisionMethod::kHybrid, CollisionMethod::kPierce}) {
    Confusion conf;
    const double best = timeQueries(cell, data, configs, m, in_collision, in, conf,
                                    false_config_classes[toString(m)]);
    if (m == CollisionMethod::kExact) {
      out.colliding = std::count(in_collision.begin(), in_collision.end(), 1);
      // Counted over the three timed repetitions.
      queries["inside_die"] = {{"point_in_solid_tests", data.inside_tests / 3},
                               {"contacts", in.contacts},
                               {"configurations", in.configs},
                               {"configurations_with_no_other_contact", in.only_configs}};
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
  return out;
}

}  // namespace props::bench
