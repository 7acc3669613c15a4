#pragma once
// The cell as the stages see it, built once per run: the die's mesh in the world and the two
// collision models of the job, one for polishing (the tool tip's contact with the die is the
// work, not a collision) and one for moves in the air (the tip against the die included). Each
// model is built when first asked (its self-pair calibration takes a moment) and is const after
// that: the trajectory stage, the collision stage and the planner's threads share it, each with
// its own data (CellCollision::makeData).

#include <memory>
#include <mutex>

#include "twin/collision/cell_collision.h"
#include "twin/core/mesh.h"

namespace props {

struct RunJob;

class CellModel {
 public:
  // Holds references to the job's robot and scenario: the job must outlive the model and stay
  // as it is.
  explicit CellModel(const RunJob& job);

  const TriangleMesh& die_W() const { return die_W_; }
  const CellCollision& polish() const;
  const CellCollision& air() const;

 private:
  const RunJob& job_;
  TriangleMesh die_W_;
  mutable std::once_flag polish_once_, air_once_;
  mutable std::unique_ptr<const CellCollision> polish_, air_;
};

}  // namespace props
