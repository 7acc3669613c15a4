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
      sample(0.0, 0, MoveKind::kApproach, 0, 0, 0), sample(0.1, 0, MoveKind::kApproach, 31, 0),
      sample(0.2, 0, MoveKind::kPolish, 20.5, 1), sample(0.3, 0, MoveKind::kPolish, 19.5, 2),
      sample(0.4, 0, MoveKind::kPolish, 20.1, 3)};
  const RunValidation v = validateRun(s, {20, 5}, 0.012);
  EXPECT_TRUE(v.validated);
  ASSERT_EQ(v.passes.size(), 1u);
  EXPECT_EQ(v.stats.samples, 3);
  EXPECT_NEAR(v.stats.mean_n, 20.033333333333333, 1e-12);
  EXPECT_NEAR(v.stats.max_err_n, 0.5, 1e-12);
  EXPECT_NEAR(v.passes[0].overshoot_n, 11.0, 1e-12);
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

}  // namespace
}  // namespace props
