#pragma once
// One figure of a run for regression checks (metrics.h compares them): its name, its value and
// how it is compared. Each stage's report gives its own (StageReport::metrics).

#include <string>

#include <nlohmann/json.hpp>

namespace props {

enum class Better { kLower, kHigher, kNone };

struct Metric {
  std::string name;      // "contact.force_rms_err_n", ...
  nlohmann::json value;  // a number, a bool or a string
  bool exact = false;    // deterministic: compared for equality
  double abs_tol = 0.0, rel_tol = 0.0;
  Better better = Better::kNone;  // which way a change is an improvement
};

// A deterministic figure: the same inputs and program give the same value, compared exactly.
Metric exactMetric(const std::string& name, nlohmann::json value);

// A figure of the simulation: compared within abs_tol + rel_tol |baseline|, better one way.
Metric toleranceMetric(const std::string& name, double value, double abs_tol, double rel_tol,
                       Better better);

}  // namespace props
