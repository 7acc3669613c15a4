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

}  // namespace props
