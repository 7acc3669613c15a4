#include "twin/pipeline/cell_model.h"

#include "twin/pipeline/run_context.h"

namespace props {

CellModel::CellModel(const RunJob& job)
    : job_(job), die_W_(transformedMesh(job.die.mesh, job.scenario.cell.die.X_WD)) {}

const CellCollision& CellModel::polish() const {
  std::call_once(polish_once_, [this] {
    polish_ = std::make_unique<const CellCollision>(job_.robot, job_.scenario.cell, die_W_);
  });
  return *polish_;
}

const CellCollision& CellModel::air() const {
  std::call_once(air_once_, [this] {
    CellCollisionOptions options;
    options.tip_against_die = true;
    air_ = std::make_unique<const CellCollision>(job_.robot, job_.scenario.cell, die_W_, options);
  });
  return *air_;
}

}  // namespace props
