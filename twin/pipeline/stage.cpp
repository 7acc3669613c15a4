#include "twin/pipeline/stage.h"

namespace props {

template <>
const std::vector<std::pair<StageStatus, const char*>>& enumNames<StageStatus>() {
  static const std::vector<std::pair<StageStatus, const char*>> t = {
      {StageStatus::kOk, "ok"},
      {StageStatus::kFailed, "failed"},
      {StageStatus::kSkipped, "skipped"},
      {StageStatus::kNotValidated, "not_validated"}};
  return t;
}

const char* toString(StageStatus status) {
  return enumName(status);
}

template <>
const std::vector<std::pair<Port, const char*>>& enumNames<Port>() {
  static const std::vector<std::pair<Port, const char*>> t = {
      {Port::kDevices, "the devices"},
      {Port::kCell, "the cell"},
      {Port::kToolPaths, "the tool paths"},
      {Port::kTrajectory, "the trajectory"},
      {Port::kCollisionCheck, "the collision check"},
      {Port::kPhysicsRun, "the physics run"}};
  return t;
}

const char* toString(Port port) {
  return enumName(port);
}

}  // namespace props
