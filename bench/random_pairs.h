#pragma once
// The random workload of `props collide-bench`: convex polytope pairs (tangent planes of
// ellipsoids of aspect 1 to 5, 0.05-0.5 m), most placed near contact (touching distance found
// along a random direction, then moved by up to 2 % of the smaller part's radius either way),
// the rest anywhere from deep overlap to half a radius apart. The first 20,000 calibrate eps_d
// (the largest margin a colliding pair needed, eq. 3-5), 100,000 more are scored.

#include "bench/collide_scoring.h"

namespace props::bench {

// The report's "random_pairs" object; fixed seed, so the same pairs every run.
json randomPairsWorkload();

}  // namespace props::bench
