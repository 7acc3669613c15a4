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
#include "twin/collision/pair_check.h"
#include "twin/core/error.h"
#include "twin/core/input_file.h"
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
// README). So large a margin makes pierce alone report nearly every near pair: it is the price
// of never missing a collision with elongated parts.
constexpr double kPierceEpsFraction = 1.25;

constexpr std::uintmax_t kMaxPairFileBytes = std::uintmax_t{256} << 20;

using nlohmann::json;

Plane planeFrom(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 4) {
    throw InputError(where + ": expected a plane [nx, ny, nz, d], got " + j.dump());
  }
  double v[4];
  for (int k = 0; k < 4; ++k) {
    if (!j[k].is_number()) throw InputError(where + ": expected numbers, got " + j.dump());
    v[k] = j[k].get<double>();
    if (!std::isfinite(v[k])) throw InputError(where + ": expected finite numbers");
  }
  Plane p;
  p.n = Vec3(v[0], v[1], v[2]);
  p.d = v[3];
  const double norm = p.n.norm();
  if (norm < 1e-12) throw InputError(where + ": zero normal [0, 0, 0]");
  if (std::abs(norm - 1.0) > 1e-4) {
    throw InputError(where + ": expected a unit normal, got one of length " + std::to_string(norm));
  }
  return p;
}

ConvexUnion partFrom(const json& j, const std::string& where) {
  if (!j.is_array() || j.empty()) {
    throw InputError(where + ": expected a non-empty list of convex polyhedra");
  }
  ConvexUnion K;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string at = where + "[" + std::to_string(i) + "]";
    if (!j[i].is_array()) throw InputError(at + ": expected a list of planes");
    if (j[i].size() > kMaxPolyhedronPlanes) {
      throw InputError(at + ": " + std::to_string(j[i].size()) + " planes; the limit is " +
                       std::to_string(kMaxPolyhedronPlanes) + " planes per polyhedron");
    }
    std::vector<Plane> planes;
    for (std::size_t k = 0; k < j[i].size(); ++k) {
      planes.push_back(planeFrom(j[i][k], at + "[" + std::to_string(k) + "]"));
    }
    try {
      K.pieces.push_back(ConvexPolyhedron::fromPlanes(std::move(planes)));
    } catch (const std::invalid_argument& e) {
      throw InputError(at + ": " + e.what());
    }
  }
  return K;
}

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
  const std::string text = readInputFile(args.pairs, "pair file", kMaxPairFileBytes);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(args.pairs + ": not valid JSON: " + e.what());
  }
  if (!doc.is_object() || !doc.contains("pairs") || !doc["pairs"].is_array()) {
    throw InputError(args.pairs + ": expected an object {\"pairs\": [...]}");
  }
  const json& list = doc["pairs"];
  std::vector<PreparedPart> a, b;
  std::vector<double> eps;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = args.pairs + ": pairs[" + std::to_string(i) + "]";
    if (!list[i].is_object() || !list[i].contains("a") || !list[i].contains("b")) {
      throw InputError(at + ": expected an object {\"a\": PART, \"b\": PART}");
    }
    a.emplace_back(partFrom(list[i]["a"], at + ".a"));
    b.emplace_back(partFrom(list[i]["b"], at + ".b"));
    eps.push_back(args.eps_d >= 0.0 ? args.eps_d
                                    : kPierceEpsFraction * std::min(boundingRadius(a.back()),
                                                                    boundingRadius(b.back())));
  }
  // The checks alone, repeated until the clock can resolve them.
  std::vector<bool> verdicts(list.size());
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
