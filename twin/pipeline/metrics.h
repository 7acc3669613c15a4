#pragma once
// The run's metrics for regression checks (props check against a baseline, props replay against
// the run it repeats): one flat list, each metric with how it is compared. A run folder's
// metrics.json and a baseline (scenarios/baselines/<name>.json) are the same schema, written and
// read here:
//   {"scenario": NAME, "props_version": V, "metrics": {NAME: {"value": X, "exact": B,
//    "abs_tol": A, "rel_tol": R, "better": "lower"|"higher"|"none"}, ...}}
// A metric holds when it is equal (exact) or |now - baseline| <= abs_tol + rel_tol |baseline|.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "twin/pipeline/metric.h"
#include "twin/pipeline/run_context.h"

namespace props {

// Every stage's metrics (StageReport::metrics), in the order the stages ran: path, trajectory
// and good path, IK, collision, contact (physics). Metrics of a stage that did not run are
// absent.
std::vector<Metric> runMetrics(const RunContext& ctx);

nlohmann::json metricsFileJson(const std::string& scenario, const std::vector<Metric>& metrics);

// Reads a metrics file or a baseline; throws InputError naming the file and the metric.
std::vector<Metric> readMetricsFile(const std::string& path);

enum class MetricStatus {
  kHolds,      // equal, or within the tolerance
  kImproved,   // beyond the tolerance, the better way
  kRegressed,  // beyond the tolerance, the worse way (or changed, for an exact metric)
  kMissing,    // in the baseline, not in the run
  kNew,        // in the run, not in the baseline
};
const char* toString(MetricStatus s);

struct MetricVerdict {
  std::string name;
  nlohmann::json baseline, now;  // null where absent
  bool exact = false;
  double abs_tol = 0.0, rel_tol = 0.0;
  MetricStatus status = MetricStatus::kHolds;
};

// Each baseline metric against the run's, with the baseline's tolerances, then the run's new
// ones; in the baseline's order.
std::vector<MetricVerdict> compareMetrics(const std::vector<Metric>& baseline,
                                          const std::vector<Metric>& now);

// True when some verdict is kRegressed or kMissing.
bool anyRegression(const std::vector<MetricVerdict>& verdicts);

// The table a person reads: metric, baseline, now, tolerance, status; only the rows that do not
// hold unless `all`.
std::string verdictTable(const std::vector<MetricVerdict>& verdicts, bool all);

nlohmann::json verdictsJson(const std::vector<MetricVerdict>& verdicts);

}  // namespace props
