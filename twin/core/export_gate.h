#pragma once
// The export gate, in one place: a run's program may be exported as validated when its one
// trajectory was followed, nothing on it collides (the collision stage: every knot and every
// move between paths) and the physics twin kept the contact force in its band (the physics
// stage). `props run`'s export stage and `props export` both decide here, from the same evidence
// read from the task in the database.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace props {

// What the collision stage found (absent: the trajectory was not checked for collisions).
struct CollisionEvidence {
  long colliding_configurations = 0;
  long colliding_moves = 0;
};

// What the physics stage found (absent: the trajectory was not simulated).
struct PhysicsEvidence {
  bool validated = false;
  std::size_t failed_segments = 0;
  std::string first_failure;  // the first failed segment in words; empty: none
};

struct GateEvidence {
  bool trajectory = false;  // the task has a trajectory that can be followed
  std::optional<CollisionEvidence> collision;
  std::optional<PhysicsEvidence> physics;
};

struct Verdict {
  bool validated = false;
  std::vector<std::string> reasons;  // why not, each in words; empty when validated
  // "validated", or the reasons joined by "; ".
  std::string text() const;
};

Verdict exportGate(const GateEvidence& evidence);

}  // namespace props
