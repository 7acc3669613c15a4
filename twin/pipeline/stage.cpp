#include "twin/pipeline/stage.h"

namespace props {

const char* toString(StageStatus status) {
  switch (status) {
    case StageStatus::kOk:
      return "ok";
    case StageStatus::kFailed:
      return "failed";
    case StageStatus::kSkipped:
      return "skipped";
    case StageStatus::kNotValidated:
      return "not_validated";
  }
  return "?";
}

}  // namespace props
