#include "twin/core/force_run.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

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

// A validation as it walks the samples: the pass and the failed segment open, the approach's
// force window, the accumulators.
struct Validator {
  const ForceBand& band;
  const double stroke_m;
  const double dt;  // the substep
  const std::size_t window_n;
  RunValidation v;
  Accumulator all, pass_acc;
  PassResult* current = nullptr;
  double approach_max = 0.0;
  bool approach_seen = false;
  // The approach's force averaged over the tool's time constant (ForceBand::min_excursion_s):
  // the impact of the preloaded tip landing is an impulse whose one-substep peak grows with the
  // substep rate; what the die feels is its mean over the time the tool responds in.
  std::vector<double> window;
  std::size_t window_at = 0;
  double window_sum = 0.0;
  double pass_start_t = 0.0, settle_t = -1.0;
  const char* open_reason = nullptr;  // the failed segment being extended
  std::size_t pass_first_failed = 0;  // v.failed's segments of the current pass start here

  // The window spans the tool's time constant in substeps (one at least, or without a substep).
  Validator(const ForceBand& b, double stroke, double substep)
      : band(b),
        stroke_m(stroke),
        dt(substep),
        window_n(substep > 0.0
                     ? std::max<std::size_t>(
                           1, static_cast<std::size_t>(std::lround(b.min_excursion_s / substep)))
                     : 1) {
    v.band = b;
  }

  // A segment just ended: it stays failed, or (short and small) becomes a blip.
  void closeSegment() {
    if (!open_reason) return;
    open_reason = nullptr;
    FailedSegment& f = v.failed.back();
    const bool hard = f.reason == "stroke limit" || f.reason == "contact loss" ||
                      f.worst_force_n > band.hardHigh() || f.worst_force_n < band.hardLow();
    const double duration = f.samples * dt;
    f.duration_s = duration;
    if (hard || duration >= band.min_excursion_s - 1e-12) return;
    v.blips.push_back(f);
    v.failed.pop_back();
  }

  // The pass just ended: its statistics and verdict.
  void closePass() {
    closeSegment();
    if (!current) return;
    current->stats = pass_acc.finish();
    current->settling_s = settle_t < 0.0 ? -1.0 : settle_t - pass_start_t;
    current->ok = v.failed.size() == pass_first_failed && !current->stroke_hit;
    pass_acc = Accumulator{};
  }

  // An approach sample: into the window whose largest mean is the approach's force.
  void approach(const RunSample& x) {
    if (!approach_seen) {
      window.assign(window_n, 0.0);
      window_at = 0;
      window_sum = 0.0;
    }
    window_sum += x.force_n - window[window_at];
    window[window_at] = x.force_n;
    window_at = (window_at + 1) % window_n;
    const double mean = window_sum / static_cast<double>(window_n);
    approach_max = approach_seen ? std::max(approach_max, mean) : mean;
    approach_seen = true;
  }

  // The first sample of a pass: the pass opened, the approach into it judged.
  void openPass(const RunSample& x) {
    closePass();
    pass_first_failed = v.failed.size();
    v.passes.push_back(PassResult{});
    current = &v.passes.back();
    current->path = x.path;
    current->pass = x.pass;
    current->overshoot_n = approach_seen ? std::max(0.0, approach_max - band.target_n) : 0.0;
    if (approach_seen && approach_max > band.hardHigh()) {
      FailedSegment f;
      f.path = x.path;
      f.pass = x.pass;
      f.first_point = f.last_point = x.global_point;
      f.t_begin_s = f.t_end_s = x.t_s;
      f.reason = "overshoot";
      f.worst_force_n = approach_max;
      v.failed.push_back(f);
    }
    approach_seen = false;
    pass_start_t = x.t_s;
    settle_t = x.t_s;
    open_reason = nullptr;
  }

  // A failing polish sample: the open segment of the same reason extended, or a new one.
  void fail(const RunSample& x, const char* reason) {
    if (open_reason && std::string(open_reason) == reason) {
      FailedSegment& f = v.failed.back();
      f.last_point = x.global_point;
      f.t_end_s = x.t_s;
      ++f.samples;
      f.worst_force_n = worse(reason, f.worst_force_n, x.force_n);
      return;
    }
    closeSegment();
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

  // A polish sample: into the pass's statistics, its settling and its failed segments.
  void polish(const RunSample& x) {
    if (!current || current->path != x.path || current->pass != x.pass) openPass(x);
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
      closeSegment();
      return;
    }
    fail(x, reason);
  }

  // One sample, by the kind of move it belongs to.
  void add(const RunSample& x) {
    v.max_joint_error_rad = std::max(v.max_joint_error_rad, x.joint_error_rad);
    v.max_tcp_error_m = std::max(v.max_tcp_error_m, (x.p_WC - x.p_WC_cmd).norm());
    if (x.kind != MoveKind::kPolish) {
      if (x.kind == MoveKind::kApproach) approach(x);
      closeSegment();
      return;
    }
    polish(x);
  }

  // The last pass closed, the run's statistics and verdict.
  RunValidation finish() {
    closePass();
    v.stats = all.finish();
    v.validated = !v.passes.empty() && std::all_of(v.passes.begin(), v.passes.end(),
                                                   [](const PassResult& p) { return p.ok; });
    return std::move(v);
  }
};

}  // namespace

RunValidation validateRun(const std::vector<RunSample>& samples, const ForceBand& band,
                          double stroke_m) {
  // The substep, from the samples' spacing: a segment of n samples lasts n substeps.
  const double dt = samples.size() > 1 ? samples[1].t_s - samples[0].t_s : 0.0;
  Validator validator(band, stroke_m, dt);
  for (const RunSample& x : samples) validator.add(x);
  return validator.finish();
}

std::string explain(const FailedSegment& f, const ForceBand& band) {
  char where[160], what[400];
  std::snprintf(where, sizeof where, "path %d pass %d, points %d-%d, t %.3f-%.3f s", f.path, f.pass,
                f.first_point, f.last_point, f.t_begin_s, f.t_end_s);
  const double ms = 1e3 * f.duration_s;
  const std::string& r = f.reason;
  if (r == "above band" || r == "below band") {
    std::snprintf(what, sizeof what,
                  "the contact force %s %.1f N, %s the band %.1f-%.1f N, for %d samples (%.0f ms):"
                  " the tool presses %s than the process asks",
                  r == "above band" ? "rose to" : "fell to", f.worst_force_n,
                  r == "above band" ? "above" : "below", band.low(), band.high(), f.samples, ms,
                  r == "above band" ? "harder" : "more lightly");
  } else if (r == "contact loss") {
    std::snprintf(what, sizeof what,
                  "the tool lost contact with the die for %d samples (%.0f ms): that stretch is "
                  "not polished (the die lower or farther than planned, or the tool lifting off)",
                  f.samples, ms);
  } else if (r == "stroke limit") {
    std::snprintf(what, sizeof what,
                  "the tool's slide reached the end of its stroke for %d samples (%.0f ms), the "
                  "force up to %.1f N: the die is higher or nearer than planned, or the arm is "
                  "off its path",
                  f.samples, ms, f.worst_force_n);
  } else if (r == "overshoot") {
    std::snprintf(what, sizeof what,
                  "the approach into the pass hit the die with %.1f N, beyond the limit %.1f N "
                  "(twice the tolerance above the target): approach more slowly",
                  f.worst_force_n, band.hardHigh());
  } else if (r == "tracking") {
    std::snprintf(what, sizeof what, "the arm did not follow its command: %s", f.detail.c_str());
  } else if (r == "unreachable") {
    std::snprintf(what, sizeof what, "the arm cannot follow this path: %s", f.detail.c_str());
  } else {
    std::snprintf(what, sizeof what, "%s", r.c_str());
  }
  return std::string(where) + ": " + what;
}

}  // namespace props
