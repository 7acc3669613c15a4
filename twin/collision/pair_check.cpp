#include "twin/collision/pair_check.h"

namespace props {

template <>
const std::vector<std::pair<CollisionMethod, const char*>>& enumNames<CollisionMethod>() {
  static const std::vector<std::pair<CollisionMethod, const char*>> t = {
      {CollisionMethod::kPierce, "pierce"},
      {CollisionMethod::kExact, "exact"},
      {CollisionMethod::kHybrid, "hybrid"}};
  return t;
}

const char* toString(CollisionMethod method) {
  return enumName(method);
}

PreparedPart::PreparedPart(ConvexUnion K_W) : part_(std::move(K_W)) {
  views_.reserve(part_.pieces.size());
  shapes_.reserve(part_.pieces.size());
  for (const ConvexPolyhedron& O : part_.pieces) {
    views_.push_back(viewOf(O));
    shapes_.emplace_back(O);
  }
}

bool membersCollide(const ConvexView& va, const ExactShape& sa, const Iso3& X_WA,
                    const ConvexView& vb, const ExactShape& sb, const Iso3& X_WB,
                    CollisionMethod method, double eps_d, PairCounters* counters) {
  if (counters) ++counters->member_pairs;
  switch (method) {
    case CollisionMethod::kPierce:
      return pierceCollide(va, vb, eps_d);
    case CollisionMethod::kExact:
      return exactWithin(sa, X_WA, sb, X_WB, kContactTolM, counters ? &counters->exact : nullptr);
    case CollisionMethod::kHybrid:
      break;
  }
  switch (pierceScreen(va, vb, kContactTolM)) {
    case PierceVerdict::kCollide:
      if (counters) ++counters->pierce_collide;
      return true;
    case PierceVerdict::kSeparate:
      if (counters) ++counters->pierce_separate;
      return false;
    case PierceVerdict::kUnsure:
      break;
  }
  return exactWithin(sa, X_WA, sb, X_WB, kContactTolM, counters ? &counters->exact : nullptr);
}

bool partsCollide(const PreparedPart& a, const PreparedPart& b, CollisionMethod method,
                  double eps_d, PairCounters* counters) {
  const Iso3 I = Iso3::Identity();
  for (int i = 0; i < a.size(); ++i) {
    for (int j = 0; j < b.size(); ++j) {
      if (membersCollide(a.view(i), a.shape(i), I, b.view(j), b.shape(j), I, method, eps_d,
                         counters)) {
        return true;
      }
    }
  }
  return false;
}

}  // namespace props
