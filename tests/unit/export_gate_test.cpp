// The export gate (twin/core/export_gate.h): validated only with a trajectory, a collision check
// that found nothing and a physics run in its band; otherwise every reason is named.

#include "twin/core/export_gate.h"

#include <gtest/gtest.h>

namespace props {
namespace {

GateEvidence good() {
  GateEvidence e;
  e.trajectory = true;
  e.collision = CollisionEvidence{0, 0};
  e.physics = PhysicsEvidence{true, 0, ""};
  return e;
}

TEST(ExportGate, ACleanCheckedAndSimulatedRunIsValidated) {
  const Verdict v = exportGate(good());
  EXPECT_TRUE(v.validated);
  EXPECT_TRUE(v.reasons.empty());
  EXPECT_EQ(v.text(), "validated");
}

TEST(ExportGate, EachMissingOrFailedCheckIsAReason) {
  GateEvidence e = good();
  e.collision.reset();
  Verdict v = exportGate(e);
  EXPECT_FALSE(v.validated);
  ASSERT_EQ(v.reasons.size(), 1u);
  EXPECT_EQ(v.reasons[0].rfind("its trajectory was not checked for collisions", 0), 0u);

  e = good();
  e.collision->colliding_moves = 2;
  v = exportGate(e);
  EXPECT_FALSE(v.validated);
  EXPECT_EQ(v.text(),
            "the collision check failed (0 colliding configurations, 2 colliding moves; "
            "collisions.json)");

  e = good();
  e.physics = PhysicsEvidence{false, 3, "path 1 pass 0 points 4-9: over"};
  v = exportGate(e);
  EXPECT_EQ(v.text(),
            "the physics gate failed (3 failed segments, first: path 1 pass 0 points "
            "4-9: over)");

  e = good();
  e.physics.reset();
  e.collision->colliding_configurations = 5;
  e.trajectory = false;
  v = exportGate(e);
  EXPECT_FALSE(v.validated);
  EXPECT_EQ(v.reasons.size(), 3u);  // no trajectory, collisions, no physics: all named
}

}  // namespace
}  // namespace props
