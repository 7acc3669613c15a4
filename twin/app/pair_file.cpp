#include "twin/app/pair_file.h"

#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "twin/core/error.h"
#include "twin/core/input_file.h"

namespace props {
namespace {

using nlohmann::json;

constexpr std::uintmax_t kMaxPairFileBytes = std::uintmax_t{256} << 20;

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

}  // namespace

std::vector<PartPair> readPairFile(const std::string& path) {
  const std::string text = readInputFile(path, "pair file", kMaxPairFileBytes);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {  // a syntax error, and a number too large for a double
    throw InputError(path + ": not valid JSON: " + e.what());
  }
  if (!doc.is_object() || !doc.contains("pairs") || !doc["pairs"].is_array()) {
    throw InputError(path + ": expected an object {\"pairs\": [...]}");
  }
  const json& list = doc["pairs"];
  std::vector<PartPair> pairs;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = path + ": pairs[" + std::to_string(i) + "]";
    if (!list[i].is_object() || !list[i].contains("a") || !list[i].contains("b")) {
      throw InputError(at + ": expected an object {\"a\": PART, \"b\": PART}");
    }
    pairs.push_back({partFrom(list[i]["a"], at + ".a"), partFrom(list[i]["b"], at + ".b")});
  }
  return pairs;
}

}  // namespace props
