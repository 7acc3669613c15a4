// props collide --pairs IN.json [--method pierce|exact|hybrid] [--eps-d M] --out OUT.json:
// collision verdicts for pairs of parts given as unions of convex polyhedra in half-space form.
//
// IN.json: {"pairs":[{"a": PART, "b": PART}, ...]}; PART is a list of convex polyhedra, each a
// list of planes [nx, ny, nz, d] (unit outward normal, inside where n.x <= d, metres).
// OUT.json: {"method": "...", "collide": [...], "ns_per_pair": X}, verdicts in input order;
// ns_per_pair times the checks alone (repeated until 20 ms have passed), not the parsing.

#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "twin/app/commands.h"
#include "twin/app/pair_file.h"
#include "twin/collision/pair_check.h"
#include "twin/core/error.h"
#include "twin/core/input_file.h"
#include "twin/files/atomic_file.h"
#include "twin/pipeline/report.h"

namespace props {
namespace {

struct CollideArgs {
  std::string pairs, method = "hybrid", out;
  double eps_d = -1.0;  // negative: the calibrated eps_d of each pair
};

// The pierce-point method's eps_d for a pair without --eps-d: this fraction of the smaller
// part's bounding radius. Calibrated by `props collide-bench` on random polytope pairs of aspect
// 1-5 near contact: 1.5 x the largest margin a colliding pair needed was 1.25 x the radius (see
// docs/benchmarks.md, 'Collision checking'). So large a margin makes pierce alone report nearly
// every near pair: it is the price of never missing a collision with elongated parts.
constexpr double kPierceEpsFraction = 1.25;

using nlohmann::json;

CollisionMethod methodFrom(const std::string& name) {
  CollisionMethod m = CollisionMethod::kHybrid;
  if (enumFrom(name, m)) return m;
  throw InputError("--method '" + name + "': expected " + enumNameList<CollisionMethod>(" or "));
}

double boundingRadius(const PreparedPart& p) {
  double r = 0.0;
  for (int i = 0; i < p.size(); ++i) r = std::max(r, p.view(i).radius);
  return r;
}

void runCollide(const CollideArgs& args) {
  const CollisionMethod method = methodFrom(args.method);
  if (args.eps_d >= 0.0 && !std::isfinite(args.eps_d))
    throw InputError("--eps-d: expected a finite length");
  const std::vector<PartPair> pairs = readPairFile(args.pairs);
  std::vector<PreparedPart> a, b;
  std::vector<double> eps;
  for (const PartPair& pair : pairs) {
    a.emplace_back(pair.a);
    b.emplace_back(pair.b);
    eps.push_back(args.eps_d >= 0.0 ? args.eps_d
                                    : kPierceEpsFraction * std::min(boundingRadius(a.back()),
                                                                    boundingRadius(b.back())));
  }
  // The checks alone, repeated until the clock can resolve them.
  std::vector<bool> verdicts(pairs.size());
  const auto start = std::chrono::steady_clock::now();
  long checked = 0;
  double elapsed_ns = 0.0;
  do {
    for (std::size_t i = 0; i < a.size(); ++i)
      verdicts[i] = partsCollide(a[i], b[i], method, eps[i]);
    checked += static_cast<long>(a.size());
    elapsed_ns =
        std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
  } while (!a.empty() && elapsed_ns < 2e7);
  json out;
  out["method"] = toString(method);
  out["collide"] = json::array();
  for (bool v : verdicts) out["collide"].push_back(v);
  out["ns_per_pair"] = checked > 0 ? elapsed_ns / static_cast<double>(checked) : 0.0;
  writeFileAtomically(args.out, out.dump(2) + "\n");
}

}  // namespace

void addCollideCommand(CLI::App& app) {
  auto args = std::make_shared<CollideArgs>();
  CLI::App* cmd = app.add_subcommand(
      "collide", "Collision verdicts for pairs of parts (unions of convex polyhedra, half-spaces)");
  cmd->add_option("--pairs", args->pairs,
                  "JSON {\"pairs\":[{\"a\": PART, \"b\": PART}]}, PART a list of polyhedra, "
                  "each a list of planes [nx, ny, nz, d] (m)")
      ->required();
  cmd->add_option("--method", args->method, "pierce, exact or hybrid")->capture_default_str();
  cmd->add_option(
      "--eps-d", args->eps_d,
      "Pierce-point margin eps_d (m); default: 1.25 x the smaller part's bounding radius, "
      "as calibrated");
  cmd->add_option("--out", args->out, "Output JSON {method, collide, ns_per_pair}")->required();
  cmd->callback([args] { runCollide(*args); });
}

}  // namespace props
