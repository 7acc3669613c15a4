#pragma once
// Parts (unions of convex polyhedra, eq. 2) against each other by one of three methods: the
// paper's pierce-point test alone, the exact check alone, or the hybrid (the default), in which
// the pierce points decide where they prove the answer and the exact check decides the rest.

#include <string>
#include <vector>

#include "twin/collision/exact_check.h"
#include "twin/core/enum_names.h"
#include "twin/core/pierce_point.h"

namespace props {

enum class CollisionMethod { kPierce, kExact, kHybrid };
template <>
const std::vector<std::pair<CollisionMethod, const char*>>& enumNames<CollisionMethod>();
const char* toString(CollisionMethod method);

// A part in the world frame, ready for any method. Build once, check many times.
class PreparedPart {
 public:
  PreparedPart() = default;
  explicit PreparedPart(ConvexUnion K_W);
  PreparedPart(PreparedPart&&) = default;
  PreparedPart& operator=(PreparedPart&&) = default;

  int size() const { return static_cast<int>(part_.pieces.size()); }
  const ConvexUnion& part() const { return part_; }
  const ConvexView& view(int i) const { return views_[i]; }
  const ExactShape& shape(int i) const { return shapes_[i]; }

 private:
  ConvexUnion part_;
  std::vector<ConvexView> views_;
  std::vector<ExactShape> shapes_;
};

// What the checks did, for reports: how often each verdict came from where.
struct PairCounters {
  long member_pairs = 0;
  long pierce_collide = 0;   // hybrid: proved colliding by the pierce points
  long pierce_separate = 0;  // hybrid: proved apart by spheres or pierce faces
  ExactCounters exact;       // exact checks run (all of them for kExact)
};

// One member pair by `method` (eps_d is used by kPierce only).
bool membersCollide(const ConvexView& va, const ExactShape& sa, const Iso3& X_WA,
                    const ConvexView& vb, const ExactShape& sb, const Iso3& X_WB,
                    CollisionMethod method, double eps_d, PairCounters* counters = nullptr);

// Any member of a against any member of b (eq. 2).
bool partsCollide(const PreparedPart& a, const PreparedPart& b, CollisionMethod method,
                  double eps_d, PairCounters* counters = nullptr);

}  // namespace props
