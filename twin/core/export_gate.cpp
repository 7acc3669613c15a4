#include "twin/core/export_gate.h"

namespace props {

std::string Verdict::text() const {
  if (validated) return "validated";
  std::string out;
  for (std::size_t i = 0; i < reasons.size(); ++i) out += (i ? "; " : "") + reasons[i];
  return out;
}

Verdict exportGate(const GateEvidence& e) {
  Verdict v;
  if (!e.trajectory) v.reasons.push_back("it has no trajectory the arm can follow");
  if (!e.collision) {
    v.reasons.push_back(
        "its trajectory was not checked for collisions (props simulate runs no collision stage; "
        "props run does)");
  } else if (e.collision->colliding_configurations != 0 || e.collision->colliding_moves != 0) {
    v.reasons.push_back(
        "the collision check failed (" + std::to_string(e.collision->colliding_configurations) +
        " colliding configurations, " + std::to_string(e.collision->colliding_moves) +
        " colliding moves; collisions.json)");
  }
  if (!e.physics) {
    v.reasons.push_back("it has no physics run");
  } else if (!e.physics->validated) {
    v.reasons.push_back(
        "the physics gate failed (" + std::to_string(e.physics->failed_segments) +
        " failed segments" +
        (e.physics->first_failure.empty() ? "" : ", first: " + e.physics->first_failure) + ")");
  }
  v.validated = v.reasons.empty();
  return v;
}

}  // namespace props
