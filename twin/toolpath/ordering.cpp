#include "twin/toolpath/ordering.h"

#include <algorithm>
#include <limits>

namespace props::toolpath {

// Orders the faces (and chooses each one's direction) to shorten the air moves between them:
// nearest neighbour from the face nearest `home`, then 2-opt moves (a reversed run of faces is
// also run backwards, so only its two ends change cost) until none helps.
void orderPlans(std::vector<FacePlan>& plans, const Vec3& home) {
  if (plans.size() < 2) return;
  std::vector<FacePlan> order;
  std::vector<bool> used(plans.size(), false);
  Vec3 at = home;
  for (std::size_t step = 0; step < plans.size(); ++step) {
    double best = std::numeric_limits<double>::max();
    std::size_t bi = 0;
    bool brev = false;
    for (std::size_t i = 0; i < plans.size(); ++i) {
      if (used[i]) continue;
      const double d0 = (plans[i].passes.front().front().p - at).norm();
      const double d1 = (plans[i].passes.back().back().p - at).norm();
      if (d0 < best) {
        best = d0;
        bi = i;
        brev = false;
      }
      if (d1 < best) {
        best = d1;
        bi = i;
        brev = true;
      }
    }
    used[bi] = true;
    order.push_back(plans[bi]);
    order.back().reversed = brev;
    at = order.back().exit().p;
  }
  auto d = [](const Vec3& a, const Vec3& b) { return (a - b).norm(); };
  bool improved = true;
  for (int sweep = 0; improved && sweep < 100; ++sweep) {
    improved = false;
    for (std::size_t a = 0; a < order.size(); ++a) {
      for (std::size_t b = a; b < order.size(); ++b) {
        const Vec3 before = a == 0 ? home : order[a - 1].exit().p;
        const bool has_after = b + 1 < order.size();
        const double old_cost = d(before, order[a].entry().p) +
                                (has_after ? d(order[b].exit().p, order[b + 1].entry().p) : 0.0);
        const double new_cost = d(before, order[b].exit().p) +
                                (has_after ? d(order[a].entry().p, order[b + 1].entry().p) : 0.0);
        if (new_cost < old_cost - 1e-12) {
          std::reverse(order.begin() + static_cast<long>(a),
                       order.begin() + static_cast<long>(b) + 1);
          for (std::size_t k = a; k <= b; ++k) order[k].reversed = !order[k].reversed;
          improved = true;
        }
      }
    }
  }
  for (FacePlan& p : order) {
    if (p.reversed) reversePlan(p);
    p.reversed = false;
  }
  plans = std::move(order);
}

}  // namespace props::toolpath
