#include "twin/pipeline/metrics.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "twin/core/enum_names.h"
#include "twin/core/error.h"
#include "twin/core/input_file.h"

namespace props {

template <>
const std::vector<std::pair<Better, const char*>>& enumNames<Better>() {
  static const std::vector<std::pair<Better, const char*>> names = {
      {Better::kLower, "lower"}, {Better::kHigher, "higher"}, {Better::kNone, "none"}};
  return names;
}

template <>
const std::vector<std::pair<MetricStatus, const char*>>& enumNames<MetricStatus>() {
  static const std::vector<std::pair<MetricStatus, const char*>> names = {
      {MetricStatus::kHolds, "holds"},
      {MetricStatus::kImproved, "improved"},
      {MetricStatus::kRegressed, "regressed"},
      {MetricStatus::kMissing, "missing"},
      {MetricStatus::kNew, "new"}};
  return names;
}

const char* toString(MetricStatus s) {
  return enumName(s);
}

namespace {

std::string valueText(const nlohmann::json& v) {
  if (v.is_null()) return "-";
  if (v.is_number_float()) {
    std::ostringstream s;
    s << std::setprecision(6) << v.get<double>();
    return s.str();
  }
  if (v.is_string()) {
    const std::string t = v.get<std::string>();
    return t.size() > 16 ? t.substr(0, 12) + "..." : t;
  }
  return v.dump();
}

}  // namespace

Metric exactMetric(const std::string& name, nlohmann::json value) {
  Metric m;
  m.name = name;
  m.value = std::move(value);
  m.exact = true;
  return m;
}

Metric toleranceMetric(const std::string& name, double value, double abs_tol, double rel_tol,
                       Better better) {
  Metric m;
  m.name = name;
  m.value = value;
  m.abs_tol = abs_tol;
  m.rel_tol = rel_tol;
  m.better = better;
  return m;
}

std::vector<Metric> runMetrics(const RunContext& ctx) {
  std::vector<Metric> m;
  for (const StageRecord& r : ctx.records) {
    if (!r.report) continue;
    const std::vector<Metric> own = r.report->metrics();
    m.insert(m.end(), own.begin(), own.end());
  }
  return m;
}

nlohmann::json metricsFileJson(const std::string& scenario, const std::vector<Metric>& metrics) {
  nlohmann::json list = nlohmann::json::object();
  for (const Metric& x : metrics) {
    nlohmann::json j = {{"value", x.value}, {"exact", x.exact}};
    if (!x.exact) {
      j["abs_tol"] = x.abs_tol;
      j["rel_tol"] = x.rel_tol;
      j["better"] = enumName(x.better);
    }
    list[x.name] = j;
  }
  // nlohmann's object keeps its keys sorted: the file's order is the names', stable to diff.
  return {{"scenario", scenario}, {"props_version", PROPS_VERSION}, {"metrics", list}};
}

std::vector<Metric> readMetricsFile(const std::string& path) {
  const std::string text = readInputFile(path, "metrics file", std::uintmax_t{16} << 20);
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON: " + e.what());
  }
  if (!doc.is_object() || !doc.contains("metrics") || !doc["metrics"].is_object()) {
    throw InputError(path + ": expected an object {\"metrics\": {NAME: {\"value\": ...}, ...}}");
  }
  std::vector<Metric> out;
  for (const auto& [name, j] : doc["metrics"].items()) {
    const std::string at = path + ": metric '" + name + "'";
    if (!j.is_object() || !j.contains("value"))
      throw InputError(at + ": expected {\"value\": ...}");
    Metric m;
    m.name = name;
    m.value = j["value"];
    m.exact = j.value("exact", false);
    if (!m.exact) {
      if (!m.value.is_number()) throw InputError(at + ": a metric with a tolerance needs a number");
      const auto number = [&](const char* key) {
        if (!j.contains(key)) return 0.0;
        if (!j[key].is_number() || !std::isfinite(j[key].get<double>()) ||
            j[key].get<double>() < 0) {
          throw InputError(at + ": '" + key + "' must be a number at least 0");
        }
        return j[key].get<double>();
      };
      m.abs_tol = number("abs_tol");
      m.rel_tol = number("rel_tol");
      const std::string better = j.value("better", std::string("none"));
      if (!enumFrom(better, m.better)) {
        throw InputError(at + ": 'better' must be " + enumNameList<Better>(" or "));
      }
    }
    out.push_back(m);
  }
  return out;
}

std::vector<MetricVerdict> compareMetrics(const std::vector<Metric>& baseline,
                                          const std::vector<Metric>& now) {
  std::vector<MetricVerdict> verdicts;
  for (const Metric& b : baseline) {
    MetricVerdict v;
    v.name = b.name;
    v.baseline = b.value;
    v.exact = b.exact;
    v.abs_tol = b.abs_tol;
    v.rel_tol = b.rel_tol;
    const Metric* n = nullptr;
    for (const Metric& x : now) {
      if (x.name == b.name) n = &x;
    }
    if (!n) {
      v.status = MetricStatus::kMissing;
      verdicts.push_back(v);
      continue;
    }
    v.now = n->value;
    if (b.exact || !b.value.is_number() || !n->value.is_number()) {
      // Exact: numbers equal as doubles (an integer count against its float reading too).
      const bool equal = (b.value.is_number() && n->value.is_number())
                             ? b.value.get<double>() == n->value.get<double>()
                             : b.value == n->value;
      v.status = equal ? MetricStatus::kHolds : MetricStatus::kRegressed;
    } else {
      const double base = b.value.get<double>(), x = n->value.get<double>();
      const double diff = x - base;
      if (std::abs(diff) <= b.abs_tol + b.rel_tol * std::abs(base)) {
        v.status = MetricStatus::kHolds;
      } else if ((b.better == Better::kLower && diff < 0) ||
                 (b.better == Better::kHigher && diff > 0)) {
        v.status = MetricStatus::kImproved;
      } else {
        v.status = MetricStatus::kRegressed;
      }
    }
    verdicts.push_back(v);
  }
  for (const Metric& x : now) {
    bool known = false;
    for (const Metric& b : baseline) known = known || b.name == x.name;
    if (known) continue;
    MetricVerdict v;
    v.name = x.name;
    v.now = x.value;
    v.exact = x.exact;
    v.status = MetricStatus::kNew;
    verdicts.push_back(v);
  }
  return verdicts;
}

bool anyRegression(const std::vector<MetricVerdict>& verdicts) {
  for (const MetricVerdict& v : verdicts) {
    if (v.status == MetricStatus::kRegressed || v.status == MetricStatus::kMissing) return true;
  }
  return false;
}

std::string verdictTable(const std::vector<MetricVerdict>& verdicts, bool all) {
  std::ostringstream out;
  out << std::left << std::setw(38) << "metric" << std::setw(18) << "baseline" << std::setw(18)
      << "now" << std::setw(22) << "tolerance"
      << "status\n";
  for (const MetricVerdict& v : verdicts) {
    if (!all && v.status == MetricStatus::kHolds) continue;
    std::ostringstream tol;
    if (v.exact) {
      tol << "exact";
    } else {
      tol << std::setprecision(3) << v.abs_tol << " + " << v.rel_tol << "x";
    }
    out << std::left << std::setw(38) << v.name << std::setw(18) << valueText(v.baseline)
        << std::setw(18) << valueText(v.now) << std::setw(22) << tol.str() << toString(v.status)
        << "\n";
  }
  return out.str();
}

nlohmann::json verdictsJson(const std::vector<MetricVerdict>& verdicts) {
  nlohmann::json list = nlohmann::json::array();
  for (const MetricVerdict& v : verdicts) {
    nlohmann::json j = {{"metric", v.name},
                        {"baseline", v.baseline},
                        {"now", v.now},
                        {"exact", v.exact},
                        {"status", toString(v.status)}};
    if (!v.exact) {
      j["abs_tol"] = v.abs_tol;
      j["rel_tol"] = v.rel_tol;
    }
    list.push_back(j);
  }
  return list;
}

}  // namespace props
