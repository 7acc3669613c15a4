#pragma once
// What `props collide-bench` scores with: posed copies of polytopes, prepared pairs, confusion
// matrices against the exact check, best-of-three timing and quantiles.

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "twin/collision/pair_check.h"
#include "twin/core/pierce_point.h"

namespace props::bench {

using nlohmann::json;

constexpr double kSafety = 1.5;  // eps_d = 1.5 x the largest margin a calibration pair needed
constexpr int kChunk = 5000;     // pairs (or configurations) posed at a time

// A posed copy of a polytope, so that timing loops read prepared data only.
struct Posed {
  std::vector<Plane> planes;
  std::vector<Vec3> vertices;
  ConvexView view;
};

Posed pose(const ConvexView& v_L, const Iso3& X);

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
  json toJson() const;
};

// Pair classes and their confusion, most errors (missed and false) first.
std::vector<std::pair<std::string, Confusion>> worstFirst(
    const std::map<std::string, Confusion>& by_class);

struct MethodScore {
  Confusion confusion;
  double ns = 0.0;
  long pairs = 0;
  double nsPerPair() const { return pairs ? ns / double(pairs) : 0.0; }
  json toJson() const {
    return json{{"confusion", confusion.toJson()}, {"ns_per_pair", nsPerPair()}};
  }
};

// Times one method over prepared pairs, best of three, and scores it against `truth`.
void score(const std::vector<BenchPair>& pairs, CollisionMethod method,
           const std::vector<char>& truth, MethodScore& s, std::vector<char>* verdicts = nullptr);

// count, min, p02, p10, p50, p90, p99, p999, max (an empty object for no values).
json quantiles(std::vector<double> v);

}  // namespace props::bench
