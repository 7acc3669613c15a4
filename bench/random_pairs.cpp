#include "bench/random_pairs.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace props::bench {
namespace {

constexpr int kPool = 400;  // random polytopes
constexpr int kCalibrationPairs = 20000;
constexpr int kScoredPairs = 100000;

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

// The pool of polytopes and the pairs drawn from it, from one generator.
struct PairSource {
  std::mt19937_64 rng{20261213};
  std::vector<PoolItem> pool;
  std::uniform_real_distribution<double> u{-1.0, 1.0}, unit{0.0, 1.0};

  PairSource() {
    pool.reserve(kPool);
    for (int i = 0; i < kPool; ++i) {
      ConvexPolyhedron O = randomPolytope(rng);
      ExactShape s(O);
      pool.push_back({std::move(O), ConvexView{}, std::move(s)});
      pool.back().view = viewOf(pool.back().O);
    }
  }

  // A pair: a at the origin, b moved along a random direction to touching, then offset.
  void next(int& ia, int& ib, Iso3& X_B) {
    const Iso3 I = Iso3::Identity();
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
  }
};

// Calibration: the margin each colliding pair needs, relative to the smaller radius.
std::vector<double> neededMargins(PairSource& source) {
  const Iso3 I = Iso3::Identity();
  const std::vector<PoolItem>& pool = source.pool;
  std::vector<double> needed;
  for (int k = 0; k < kCalibrationPairs; ++k) {
    int ia, ib;
    Iso3 X_B;
    source.next(ia, ib, X_B);
    if (!exactWithin(pool[ia].exact, I, pool[ib].exact, X_B)) continue;
    const Posed b = pose(pool[ib].view, X_B);
    needed.push_back(pierceNeededMargin(pool[ia].view, b.view) /
                     std::min(pool[ia].view.radius, pool[ib].view.radius));
  }
  return needed;
}

struct RandomScores {
  MethodScore pierce, hybrid, exact;
  std::vector<double> error_m, error_rel;
};

// Scores one chunk of fresh pairs with each method.
void scoreChunk(PairSource& source, double kappa, RandomScores& s) {
  const Iso3 I = Iso3::Identity();
  const std::vector<PoolItem>& pool = source.pool;
  std::vector<Posed> posed;
  posed.reserve(kChunk);
  std::vector<BenchPair> pairs;
  std::vector<char> truth;
  for (int k = 0; k < kChunk; ++k) {
    int ia, ib;
    Iso3 X_B;
    source.next(ia, ib, X_B);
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
      s.error_m.push_back(e);
      s.error_rel.push_back(e / r);
    }
  }
  score(pairs, CollisionMethod::kPierce, truth, s.pierce);
  score(pairs, CollisionMethod::kHybrid, truth, s.hybrid);
  score(pairs, CollisionMethod::kExact, truth, s.exact);
}

}  // namespace

json randomPairsWorkload() {
  PairSource source;
  const std::vector<double> needed = neededMargins(source);
  const double kappa = kSafety * *std::max_element(needed.begin(), needed.end());
  // Scoring, a chunk at a time.
  RandomScores s;
  for (int done = 0; done < kScoredPairs; done += kChunk) scoreChunk(source, kappa, s);
  json j;
  j["pairs_scored"] = kScoredPairs;
  j["pairs_calibration"] = kCalibrationPairs;
  j["eps_d"] = {{"rule", "eps_d = kappa x the smaller part's bounding radius"},
                {"kappa", kappa},
                {"needed_margin_relative", quantiles(needed)}};
  j["near_miss_error_m"] = quantiles(s.error_m);
  j["near_miss_error_relative"] = quantiles(s.error_rel);
  j["pierce"] = s.pierce.toJson();
  j["hybrid"] = s.hybrid.toJson();
  j["exact"] = s.exact.toJson();
  return j;
}

}  // namespace props::bench
