// Validation of recorded runs (twin/core/force_run.h): pass statistics, failed segments with
// their reasons and points, and the gate.

#include "twin/core/force_run.h"

#include <gtest/gtest.h>

namespace props {
namespace {

RunSample sample(double t, int pass, MoveKind kind, double force, int point, int contacts = 1,
                 double compression = 0.005) {
  RunSample x;
  x.t_s = t;
  x.path = 0;
  x.pass = pass;
  x.kind = kind;
  x.force_n = force;
  x.spring_force_n = force;
  x.point = x.global_point = point;
  x.contacts = contacts;
  x.compression_m = compression;
  return x;
}

TEST(ForceRun, PassesInBandValidate) {
  std::vector<RunSample> s = {
      sample(0.0, 0, MoveKind::kApproach, 0, 0, 0), sample(0.1, 0, MoveKind::kApproach, 29, 0),
      sample(0.2, 0, MoveKind::kPolish, 20.5, 1), sample(0.3, 0, MoveKind::kPolish, 19.5, 2),
      sample(0.4, 0, MoveKind::kPolish, 20.1, 3)};
  const RunValidation v = validateRun(s, {20, 5}, 0.012);
  EXPECT_TRUE(v.validated);
  ASSERT_EQ(v.passes.size(), 1u);
  EXPECT_EQ(v.stats.samples, 3);
  EXPECT_NEAR(v.stats.mean_n, 20.033333333333333, 1e-12);
  EXPECT_NEAR(v.stats.max_err_n, 0.5, 1e-12);
  EXPECT_NEAR(v.passes[0].overshoot_n, 9.0, 1e-12);
  EXPECT_NEAR(v.passes[0].settling_s, 0.2, 1e-12);  // within 2 % from t = 0.4
  EXPECT_DOUBLE_EQ(v.stats.in_band_fraction(), 1.0);
}

TEST(ForceRun, FailedSegmentsNameTheirPassesPointsAndReasons) {
  std::vector<RunSample> s = {sample(0.0, 0, MoveKind::kPolish, 20, 1),
                              sample(0.1, 0, MoveKind::kPolish, 26, 2),
                              sample(0.2, 0, MoveKind::kPolish, 28, 3),
                              sample(0.3, 0, MoveKind::kPolish, 20, 4),
                              sample(0.4, 0, MoveKind::kRetract, 0, 5, 0),
                              sample(0.5, 1, MoveKind::kPolish, 0, 7, 0),
                              sample(0.6, 1, MoveKind::kPolish, 0, 8, 0),
                              sample(0.7, 2, MoveKind::kPolish, 90, 9, 1, 0.012)};
  const RunValidation v = validateRun(s, {20, 5}, 0.012);
  EXPECT_FALSE(v.validated);
  ASSERT_EQ(v.passes.size(), 3u);
  ASSERT_EQ(v.failed.size(), 3u);
  EXPECT_EQ(v.failed[0].reason, "above band");
  EXPECT_EQ(v.failed[0].pass, 0);
  EXPECT_EQ(v.failed[0].first_point, 2);
  EXPECT_EQ(v.failed[0].last_point, 3);
  EXPECT_EQ(v.failed[0].samples, 2);
  EXPECT_DOUBLE_EQ(v.failed[0].worst_force_n, 28);
  EXPECT_EQ(v.failed[1].reason, "contact loss");
  EXPECT_EQ(v.failed[1].pass, 1);
  EXPECT_EQ(v.failed[2].reason, "stroke limit");
  EXPECT_TRUE(v.passes[2].stroke_hit);
  EXPECT_EQ(v.stats.contact_loss, 2);
  EXPECT_EQ(v.passes[1].settling_s, -1.0);
}

TEST(ForceRun, NoPolishSamplesDoNotValidate) {
  const RunValidation v = validateRun({sample(0, 0, MoveKind::kLink, 0, 0, 0)}, {20, 5}, 0.01);
  EXPECT_FALSE(v.validated);
}

TEST(ForceRun, AStrokeHitFailsAPassWhoseForcesAreInBand) {
  // The spring on its stroke limit fails the pass even when the force reads in band.
  std::vector<RunSample> s = {sample(0.0, 0, MoveKind::kPolish, 20, 1),
                              sample(0.1, 0, MoveKind::kPolish, 21, 2, 1, 0.01195),
                              sample(0.2, 0, MoveKind::kPolish, 20, 3)};
  const RunValidation v = validateRun(s, {20, 5}, 0.012);
  ASSERT_EQ(v.passes.size(), 1u);
  EXPECT_TRUE(v.passes[0].stroke_hit);
  EXPECT_FALSE(v.passes[0].ok);
  EXPECT_FALSE(v.validated);
  ASSERT_EQ(v.failed.size(), 1u);
  EXPECT_EQ(v.failed[0].reason, "stroke limit");
  EXPECT_EQ(v.passes[0].stats.in_band, 3);
}

TEST(ForceRun, AnInBandForceWithoutContactIsNotInBand) {
  // A force reading in band while no contact is reported counts as contact loss, not in band.
  std::vector<RunSample> s = {sample(0.0, 0, MoveKind::kPolish, 20, 1),
                              sample(0.1, 0, MoveKind::kPolish, 20, 2, 0)};
  const RunValidation v = validateRun(s, {20, 5}, 0.012);
  ASSERT_EQ(v.passes.size(), 1u);
  EXPECT_EQ(v.passes[0].stats.in_band, 1);
  EXPECT_EQ(v.stats.contact_loss, 1);
  EXPECT_FALSE(v.passes[0].ok);
  EXPECT_FALSE(v.validated);
}

// A pass at 1 kHz with the force at `force` from sample `from` for `count` samples, else 20 N.
std::vector<RunSample> excursion(double force, int from, int count, int contacts = 1) {
  std::vector<RunSample> s;
  for (int i = 0; i < 100; ++i) {
    const bool out = i >= from && i < from + count;
    s.push_back(sample(1e-3 * i, 0, MoveKind::kPolish, out ? force : 20.0, i, out ? contacts : 1));
  }
  return s;
}

TEST(ForceRun, AnExcursionShorterThanTheToolsTimeConstantIsABlip) {
  ForceBand band{20, 5, 0.02};
  // 19 ms at 28 N: under the 20 ms time constant and inside twice the tolerance.
  const RunValidation short_one = validateRun(excursion(28, 40, 19), band, 0.012);
  EXPECT_TRUE(short_one.validated);
  EXPECT_TRUE(short_one.failed.empty());
  ASSERT_EQ(short_one.blips.size(), 1u);
  EXPECT_EQ(short_one.blips[0].reason, "above band");
  EXPECT_EQ(short_one.blips[0].samples, 19);
  EXPECT_NEAR(short_one.blips[0].duration_s, 0.019, 1e-9);
  EXPECT_DOUBLE_EQ(short_one.blips[0].worst_force_n, 28);
  // 20 ms: as long as the time constant, it fails, with its points and duration.
  const RunValidation long_one = validateRun(excursion(28, 40, 20), band, 0.012);
  EXPECT_FALSE(long_one.validated);
  ASSERT_EQ(long_one.failed.size(), 1u);
  EXPECT_EQ(long_one.failed[0].first_point, 40);
  EXPECT_EQ(long_one.failed[0].last_point, 59);
  EXPECT_TRUE(long_one.blips.empty());
  // Without a time constant (0) every excursion fails, as before.
  EXPECT_FALSE(validateRun(excursion(28, 40, 1), ForceBand{20, 5}, 0.012).validated);
}

TEST(ForceRun, BeyondTwiceTheToleranceOrContactLossFailsHoweverShort) {
  ForceBand band{20, 5, 0.02};
  const RunValidation high = validateRun(excursion(30.5, 40, 1), band, 0.012);
  EXPECT_FALSE(high.validated);
  ASSERT_EQ(high.failed.size(), 1u);
  EXPECT_EQ(high.failed[0].reason, "above band");
  const RunValidation low = validateRun(excursion(9.5, 40, 1), band, 0.012);
  EXPECT_FALSE(low.validated);
  EXPECT_EQ(low.failed.at(0).reason, "below band");
  // Just inside the hard limits: blips.
  EXPECT_TRUE(validateRun(excursion(29.9, 40, 1), band, 0.012).validated);
  EXPECT_TRUE(validateRun(excursion(10.1, 40, 1), band, 0.012).validated);
  const RunValidation lost = validateRun(excursion(20, 40, 1, 0), band, 0.012);
  EXPECT_FALSE(lost.validated);
  EXPECT_EQ(lost.failed.at(0).reason, "contact loss");
}

TEST(ForceRun, ApproachOvershootIsTheForceOverTheTimeConstant) {
  // The approach lands with a one-sample impact of 40 N, then 20 N: averaged over 20 ms it is
  // (40 + 19 x 20) / 20 = 21 N; a 40 N push held for 20 ms fails the pass ("overshoot").
  auto run = [](int impact_samples) {
    std::vector<RunSample> s;
    for (int i = 0; i < 50; ++i) {
      const double f = i < 10 ? 0.0 : (i < 10 + impact_samples ? 40.0 : 20.0);
      s.push_back(sample(1e-3 * i, 0, MoveKind::kApproach, f, 0, i < 10 ? 0 : 1));
    }
    for (int i = 50; i < 100; ++i) s.push_back(sample(1e-3 * i, 0, MoveKind::kPolish, 20, i));
    return validateRun(s, ForceBand{20, 5, 0.02}, 0.012);
  };
  const RunValidation impact = run(1);
  EXPECT_TRUE(impact.validated);
  EXPECT_NEAR(impact.passes.at(0).overshoot_n, 1.0, 1e-9);
  const RunValidation push = run(20);
  EXPECT_FALSE(push.validated);
  ASSERT_EQ(push.failed.size(), 1u);
  EXPECT_EQ(push.failed[0].reason, "overshoot");
  EXPECT_NEAR(push.failed[0].worst_force_n, 40.0, 1e-9);
}

TEST(ForceRun, EachFailureIsExplainedInWords) {
  const ForceBand band{20, 5, 0.02};
  const RunValidation v = validateRun(excursion(27, 10, 30), band, 0.012);
  ASSERT_EQ(v.failed.size(), 1u);
  const std::string why = explain(v.failed[0], band);
  for (const char* part :
       {"path 0 pass 0", "points 10-39", "27.0 N", "15.0-25.0 N", "30 ms", "harder"}) {
    EXPECT_NE(why.find(part), std::string::npos) << part << ": " << why;
  }
  FailedSegment f;
  f.reason = "stroke limit";
  EXPECT_NE(explain(f, band).find("end of its stroke"), std::string::npos);
  f.reason = "tracking";
  f.detail = "joint j2 lagged";
  EXPECT_NE(explain(f, band).find("joint j2 lagged"), std::string::npos);
}

}  // namespace
}  // namespace props
