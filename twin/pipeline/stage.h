#pragma once
// A stage of the run: one step of the job (store the devices, build the trajectory, check it for
// collisions, simulate it, draw it...), with one interface. A stage reads the run context and adds
// its typed result to it; its status says how it went. Expected outcomes (a colliding program, a
// run that fails validation, nothing to follow) are statuses, never exceptions; an exception is
// bad input or a broken machine, and stops the run with nothing published.

#include <string>

#include "twin/core/enum_names.h"

namespace props {

struct RunContext;

enum class StageStatus { kOk, kFailed, kSkipped, kNotValidated };
template <>
const std::vector<std::pair<StageStatus, const char*>>& enumNames<StageStatus>();
// "ok", "failed", "skipped", "not_validated".
const char* toString(StageStatus status);

// What a stage says of itself when it ends.
struct StageOutcome {
  StageStatus status = StageStatus::kOk;
  std::string note;  // why it failed or was skipped; empty otherwise
};

class Stage {
 public:
  virtual ~Stage() = default;
  virtual const char* name() const = 0;
  // True when the stage follows the run's trajectory: its record then names it
  // (StageRecord::trajectory_sha256).
  virtual bool usesTrajectory() const { return false; }
  virtual StageOutcome run(RunContext& context) = 0;
};

// A stage as it ran: its name, outcome, the trajectory it used and its time.
struct StageRecord {
  std::string name;
  StageOutcome outcome;
  std::string trajectory_sha256;  // empty: the stage did not use the trajectory
  double wall_s = 0.0;
};

}  // namespace props
