#include "twin/core/force_run.h"

#include <algorithm>
#include <cmath>

namespace props {
namespace {

constexpr double kStrokeMargin_m = 1e-4;  // within this of the stroke counts as on the limit
constexpr double kSettleFraction = 0.02;  // settled: within 2 % of the target

// Sums for mean, RMS and max; finished by finish().
struct Accumulator {
  ForceStats s;
  double sum = 0.0, sum_sq = 0.0, spring_sq = 0.0;
  int in_contact = 0;

  void add(const RunSample& x, const ForceBand& band) {
    ++s.samples;
    const double err = x.force_n - band.target_n;
    sum += x.force_n;
    sum_sq += err * err;
    s.max_err_n = std::max(s.max_err_n, std::abs(err));
    if (x.force_n >= band.low() && x.force_n <= band.high() && x.contacts > 0) ++s.in_band;
    if (x.contacts == 0) {
      ++s.contact_loss;
    } else {
      ++in_contact;
      const double d = x.spring_force_n - x.force_n;
      spring_sq += d * d;
    }
  }
  ForceStats finish() const {
    ForceStats out = s;
    if (s.samples) {
      out.mean_n = sum / s.samples;
      out.rms_err_n = std::sqrt(sum_sq / s.samples);
    }
    if (in_contact) out.spring_rms_err_n = std::sqrt(spring_sq / in_contact);
    return out;
  }
};

// Why a polish sample fails, or nullptr when it passes.
const char* failureOf(const RunSample& x, const ForceBand& band, double stroke_m) {
  if (x.compression_m >= stroke_m - kStrokeMargin_m) return "stroke limit";
  if (x.contacts == 0) return "contact loss";
  if (x.force_n > band.high()) return "above band";
  if (x.force_n < band.low()) return "below band";
  return nullptr;
}

double worse(const char* reason, double a, double b) {
  // Above band and stroke limit: the largest force is the worst; else the smallest.
  const bool high = std::string(reason) == "above band" || std::string(reason) == "stroke limit";
  return high ? std::max(a, b) : std::min(a, b);
}

}  // namespace

RunValidation validateRun(const std::vector<RunSample>& samples, const ForceBand& band,
                          double stroke_m) {
  RunValidation v;
  v.band = band;
  Accumulator all, pass_acc;
  PassResult* current = nullptr;
  double approach_max = 0.0;
  bool approach_seen = false;
  double pass_start_t = 0.0, settle_t = -1.0;
  const char* open_reason = nullptr;  // the failed segment being extended

  auto closePass = [&] {
    if (!current) return;
    current->stats = pass_acc.finish();
    current->settling_s = settle_t < 0.0 ? -1.0 : settle_t - pass_start_t;
    current->ok = current->stats.in_band == current->stats.samples && !current->stroke_hit;
    pass_acc = Accumulator{};
  };

  for (const RunSample& x : samples) {
    v.max_joint_error_rad = std::max(v.max_joint_error_rad, x.joint_error_rad);
    v.max_tcp_error_m = std::max(v.max_tcp_error_m, (x.p_WC - x.p_WC_cmd).norm());
    if (x.kind != MoveKind::kPolish) {
      if (x.kind == MoveKind::kApproach) {
        approach_max = approach_seen ? std::max(approach_max, x.force_n) : x.force_n;
        approach_seen = true;
      }
      open_reason = nullptr;
      continue;
    }
    if (!current || current->path != x.path || current->pass != x.pass) {
      closePass();
      v.passes.push_back(PassResult{});
      current = &v.passes.back();
      current->path = x.path;
      current->pass = x.pass;
      current->overshoot_n = approach_seen ? std::max(0.0, approach_max - band.target_n) : 0.0;
      approach_seen = false;
      pass_start_t = x.t_s;
      settle_t = x.t_s;
      open_reason = nullptr;
    }
    all.add(x, band);
    pass_acc.add(x, band);
    // Settled from the sample after the last one outside 2 % of the target.
    if (std::abs(x.force_n - band.target_n) > kSettleFraction * band.target_n || !x.contacts) {
      settle_t = -1.0;
    } else if (settle_t < 0.0) {
      settle_t = x.t_s;
    }
    const char* reason = failureOf(x, band, stroke_m);
    if (reason && std::string(reason) == "stroke limit") current->stroke_hit = true;
    if (!reason) {
      open_reason = nullptr;
      continue;
    }
    if (open_reason && std::string(open_reason) == reason) {
      FailedSegment& f = v.failed.back();
      f.last_point = x.global_point;
      f.t_end_s = x.t_s;
      ++f.samples;
      f.worst_force_n = worse(reason, f.worst_force_n, x.force_n);
      continue;
    }
    FailedSegment f;
    f.path = x.path;
    f.pass = x.pass;
    f.first_point = f.last_point = x.global_point;
    f.t_begin_s = f.t_end_s = x.t_s;
    f.samples = 1;
    f.reason = reason;
    f.worst_force_n = x.force_n;
    v.failed.push_back(f);
    open_reason = reason;
  }
  closePass();
  v.stats = all.finish();
  v.validated = !v.passes.empty() && std::all_of(v.passes.begin(), v.passes.end(),
                                                 [](const PassResult& p) { return p.ok; });
  return v;
}

}  // namespace props
