#include "bench/collide_scoring.h"

#include <algorithm>
#include <chrono>

namespace props::bench {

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

json Confusion::toJson() const {
  const long negatives = fp + tn, total = tp + fn + fp + tn;
  return {{"collide_and_reported", tp},
          {"missed", fn},
          {"false_alarms", fp},
          {"free_and_clear", tn},
          {"false_alarm_rate_of_free", negatives ? double(fp) / double(negatives) : 0.0},
          {"false_alarm_rate_of_all", total ? double(fp) / double(total) : 0.0}};
}

std::vector<std::pair<std::string, Confusion>> worstFirst(
    const std::map<std::string, Confusion>& by_class) {
  std::vector<std::pair<std::string, Confusion>> out(by_class.begin(), by_class.end());
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.second.fn + a.second.fp > b.second.fn + b.second.fp;
  });
  return out;
}

void score(const std::vector<BenchPair>& pairs, CollisionMethod method,
           const std::vector<char>& truth, MethodScore& s, std::vector<char>* verdicts) {
  using Clock = std::chrono::steady_clock;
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

}  // namespace props::bench
