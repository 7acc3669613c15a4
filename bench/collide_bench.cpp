#include "bench/collide_bench.h"

#include "bench/cell_workload.h"
#include "bench/random_pairs.h"
#include "twin/core/error.h"

namespace props::bench {

nlohmann::json runCollideBench(const CollideBenchOptions& args) {
  json out;
  if (!args.cell_only) out["random_pairs"] = randomPairsWorkload();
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
  return out;
}

}  // namespace props::bench
