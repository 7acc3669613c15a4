#pragma once
// A recorded physics run and its validation: the contact force along the approach direction over
// each polish pass against the scenario's band [target - tolerance, target + tolerance], and the
// gate that keeps a path whose force left its band from being exported. The recording comes from
// the physics adapter (twin/physics); the validation is plain arithmetic on it.

#include <string>
#include <vector>

#include "twin/core/tool_path.h"

namespace props {

// One substep of a run.
struct RunSample {
  double t_s = 0.0;
  int path = -1;  // the ToolPath and its point the move heads for
  int point = -1;
  int global_point = -1;  // that point counted over every path (run_sample.path_index)
  int pass = 0;
  MoveKind kind = MoveKind::kLink;  // of the move (segmentKind)
  Vec3 p_WC_cmd = Vec3::Zero();     // commanded TCP
  Vec3 p_WC = Vec3::Zero();         // actual TCP (the arm as simulated, zero compression)
  double joint_error_rad = 0.0;     // largest |q_cmd - q| over the arm's joints
  double compression_m = 0.0;       // of the tool's spring, from its joint
  double force_n = 0.0;             // on the die along the tool axis (pressing: positive)
  double lateral_force_n = 0.0;     // the rest of the contact force
  double spring_force_n = 0.0;      // the spring model: stiffness x compression + preload
  int contacts = 0;                 // contact points carrying force
  Vec3 p_W_contact = Vec3::Zero();  // their force-weighted mean (zero without contact)
  // Their normals' force-weighted mean, out of the die (zero without contact). Kept in memory
  // for the benchmark and tests only: run.samples and the database do not store it.
  Vec3 n_W_contact = Vec3::Zero();
};

// The band and the rules of the gate. An excursion out of the band fails its pass when it lasts
// at least min_excursion_s, or goes beyond twice the tolerance (the hard limit), or the tool
// lost contact or reached its stroke. A shorter, smaller one is a blip: reported, not failing.
// min_excursion_s is the tool's own time constant, damping / stiffness (20 ms for the default
// tool's 40 N s/m and 2,000 N/m): the compliant tool does not follow a disturbance shorter than
// that, and the polish a pass leaves (Preston: removal ~ pressure x speed x time) changes by
// less than the band allows over it. 0: every sample out of band fails its pass.
struct ForceBand {
  double target_n = 20.0;
  double tolerance_n = 5.0;
  double min_excursion_s = 0.0;
  double low() const { return target_n - tolerance_n; }
  double high() const { return target_n + tolerance_n; }
  double hardLow() const { return target_n - 2.0 * tolerance_n; }
  double hardHigh() const { return target_n + 2.0 * tolerance_n; }
};

// A stretch of a polish pass where the force left its band, or the tool lost contact or ran
// onto its stroke limit; or a path the arm cannot follow ("unreachable", no samples).
struct FailedSegment {
  int path = -1;
  int pass = 0;
  int first_point = -1, last_point = -1;  // global point indices
  double t_begin_s = 0.0, t_end_s = 0.0;
  int samples = 0;
  double duration_s = 0.0;  // samples x the substep
  // "above band", "below band", "contact loss", "stroke limit", "overshoot" (the approach into
  // the pass beyond the hard limit), "tracking" (the arm off its command, see simulate.h),
  // "unreachable"
  std::string reason;
  double worst_force_n = 0.0;
  std::string detail;  // for "unreachable": the point and the IK status; "tracking": the joint
};

// The failure in words for a robot programmer: where, what, for how long, what it means.
std::string explain(const FailedSegment& f, const ForceBand& band);

struct ForceStats {
  int samples = 0;
  double mean_n = 0.0;
  double rms_err_n = 0.0;  // against the target
  double max_err_n = 0.0;
  int in_band = 0;
  int contact_loss = 0;
  double spring_rms_err_n = 0.0;  // spring model against the measured force, samples in contact
  double in_band_fraction() const { return samples ? static_cast<double>(in_band) / samples : 0; }
};

struct PassResult {
  int path = -1;
  int pass = 0;
  ForceStats stats;
  // Largest force on the approach into this pass above the target, the force averaged over
  // ForceBand::min_excursion_s (one sample when that is 0).
  double overshoot_n = 0.0;
  double settling_s = -1.0;  // from the pass's start until the force stays within 2 % of the
                             // target (-1: it never does)
  bool stroke_hit = false;
  bool ok = false;
};

struct RunValidation {
  ForceBand band;
  ForceStats stats;  // over every polish sample
  std::vector<PassResult> passes;
  std::vector<FailedSegment> failed;
  std::vector<FailedSegment> blips;  // excursions shorter and smaller than fail (see ForceBand)
  double max_joint_error_rad = 0.0;
  double max_tcp_error_m = 0.0;
  bool validated = false;  // every pass in band, in contact and off its stroke limit
};

// Validates the polish samples pass by pass. `stroke_m` flags samples whose compression reaches
// the stroke (within 0.1 mm). A pass fails on a failed segment in it, or when the force on the
// approach into it overshoots beyond the hard limit.
RunValidation validateRun(const std::vector<RunSample>& samples, const ForceBand& band,
                          double stroke_m);

}  // namespace props
