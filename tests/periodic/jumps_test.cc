#include "hertzcont/periodic/jumps.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace hertzcont {
namespace {

// A plain harmonic balance curve up from omega_min, to its first fold: a jump up found
// independently of the jumps search.
FrequencyResponse FirstFoldFromBelow(double sigma, double zeta, double omega_min,
                                     double omega_max) {
  FrequencyResponseOptions from_below;
  from_below.omega_min = omega_min;
  from_below.omega_max = omega_max;
  from_below.stability = false;
  from_below.continuation.stop_after_folds = 1;
  return HertzFrequencyResponse(sigma, zeta, from_below);
}

TEST(JumpsOptions, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(JumpsOptions{}.IsValid(&why)) << why;
  JumpsOptions bad;
  bad.omega_min = 0.0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_EQ(why, "omega_min = 0 must lie in (0, 1)");
  JumpsOptions nested;
  nested.response.harmonic_balance_tangent_angle = 2.0;
  EXPECT_FALSE(nested.IsValid(&why));
  EXPECT_EQ(why.rfind("response.", 0), 0u) << why;
  EXPECT_THROW(HertzJumps(0.013, 0.005, bad), std::invalid_argument);
  EXPECT_THROW(HertzJumps(-0.013, 0.005), std::invalid_argument);  // as HertzFrequencyResponse
}

TEST(HertzJumps, TheBenchmarkCurvesJumpsAreItsFolds) {
  // The path comes down from 1.05 at a looser truncation tolerance and refines each fold at
  // the curve's: the folds of the whole curve traced up from 0.85 (measured equal to 1e-15)
  // and shooting's (2e-13), within the 1e-9.
  const Jumps jumps = HertzJumps(0.013, 0.005);
  ASSERT_TRUE(jumps.ok()) << jumps.response.BriefReport();
  EXPECT_EQ(jumps.method, PeriodicMethod::kHarmonicBalance);
  EXPECT_TRUE(jumps.note.empty()) << jumps.note;
  EXPECT_EQ(jumps.options.omega_max, 1.05);  // sqrt(1 + 2 sigma) = 1.013, clamped
  ASSERT_EQ(jumps.response.folds.size(), 2u);
  const std::string report = jumps.BriefReport();
  EXPECT_EQ(report.rfind("jumps (harmonic balance): down at omega = 0.95637823577", 0), 0u)
      << report;
  EXPECT_NE(report.find(", up at omega = 0.98339331036"), std::string::npos) << report;
  EXPECT_NE(report.find("; frequency response: "), std::string::npos) << report;
  EXPECT_EQ(jumps.response.folds[0].jump, "down");
  EXPECT_EQ(jumps.response.folds[1].jump, "up");
  FrequencyResponseOptions whole;
  whole.stability = false;
  const FrequencyResponse curve = HertzFrequencyResponse(0.013, 0.005, whole);
  ASSERT_EQ(curve.folds.size(), 2u) << curve.BriefReport();
  JumpsOptions shooting;
  shooting.response.method = PeriodicMethod::kShooting;
  const Jumps exact = HertzJumps(0.013, 0.005, shooting);
  ASSERT_TRUE(exact.ok()) << exact.response.BriefReport();
  EXPECT_EQ(exact.method, PeriodicMethod::kShooting);
  ASSERT_EQ(exact.response.folds.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(jumps.response.folds[i].omega, curve.folds[i].omega, 1e-9) << i;
    EXPECT_NEAR(jumps.response.folds[i].omega, exact.response.folds[i].omega, 1e-9) << i;
  }
}

TEST(HertzJumps, AResonanceThatBouncesPastOmegaMinHasItsJumpUpOnly) {
  // sigma = 0.2, zeta = 0.005: the resonant branch still bounces at omega_min = 0.2, so its
  // jump down lies below; the jump up is the small-amplitude branch's fold, found from below
  // from above the superharmonic loops (0.55). With the switched damping force sampled
  // (clamped_contact_damping = false) harmonic balance stalls on the bouncing path (eta_min =
  // -52 at 0.287) and shooting traces it; the jump up keeps contact (eta_min = -1.31), where a
  // plain harmonic balance curve from 0.55 locates the same fold independently (measured
  // equal to 12 digits). With the clamped damping (the default) harmonic balance traces the
  // bouncing path itself, to the same verdict and fold.
  JumpsOptions sampled;
  sampled.response.harmonic_balance.clamped_contact_damping = false;
  const Jumps jumps = HertzJumps(0.2, 0.005, sampled);
  ASSERT_TRUE(jumps.ok()) << jumps.response.BriefReport();
  EXPECT_EQ(jumps.method, PeriodicMethod::kShooting);
  EXPECT_EQ(jumps.note.rfind("harmonic balance stalled at omega = ", 0), 0u) << jumps.note;
  EXPECT_NE(jumps.note.find("its jump down lies below omega_min"), std::string::npos) << jumps.note;
  ASSERT_EQ(jumps.response.folds.size(), 1u);
  EXPECT_EQ(jumps.response.folds[0].jump, "up");
  const FrequencyResponse below = FirstFoldFromBelow(0.2, 0.005, 0.55, 1.0);
  ASSERT_EQ(below.folds.size(), 1u) << below.BriefReport();
  EXPECT_NEAR(jumps.response.folds[0].omega, below.folds[0].omega, 1e-8);
  EXPECT_GT(jumps.response.folds[0].orbit.eta_min, -1.5);
  const Jumps clamped = HertzJumps(0.2, 0.005);
  ASSERT_TRUE(clamped.ok()) << clamped.response.BriefReport();
  EXPECT_EQ(clamped.method, PeriodicMethod::kHarmonicBalance);
  EXPECT_NE(clamped.note.find("its jump down lies below omega_min"), std::string::npos)
      << clamped.note;
  ASSERT_EQ(clamped.response.folds.size(), 1u);
  EXPECT_NEAR(clamped.response.folds[0].omega, below.folds[0].omega, 1e-8);
  // Without the fallback the stall is the result.
  JumpsOptions no_fallback = sampled;
  no_fallback.fall_back_to_shooting = false;
  const Jumps stalled = HertzJumps(0.2, 0.005, no_fallback);
  EXPECT_FALSE(stalled.ok());
  EXPECT_EQ(stalled.method, PeriodicMethod::kHarmonicBalance);
  EXPECT_TRUE(stalled.note.empty()) << stalled.note;
  ASSERT_FALSE(stalled.response.points.empty());
  EXPECT_TRUE(stalled.response.points.back().contact_loss);
}

TEST(HertzJumps, ADeepImpactingJumpDownIsFollowedByTheResonancesJumpUp) {
  // sigma = 0.018, zeta = 0.005: the jump down lies deep in contact loss (0.708, eta_min =
  // -4.65). With its path at 100 times the tolerance, where the contact is open as elsewhere,
  // harmonic balance's branch had folded a second time 1.0e-4 above it (the truncation's
  // artefact: shooting's branch runs on), and that fold was reported as the jump up. The path
  // keeps the full tolerance where the contact opens: the jump up is the resonance's, in
  // contact, the first fold of a plain harmonic balance curve from below (measured equal to
  // 12 digits); the jump down is refined by shooting (as `jumps` asks).
  JumpsOptions options;
  options.response.refine_folds_by_shooting = true;
  const Jumps jumps = HertzJumps(0.018, 0.005, options);
  ASSERT_TRUE(jumps.ok()) << jumps.BriefReport();
  EXPECT_EQ(jumps.method, PeriodicMethod::kHarmonicBalance);
  ASSERT_EQ(jumps.response.folds.size(), 2u);
  const ResponseEvent& down = jumps.response.folds[0];
  const ResponseEvent& up = jumps.response.folds[1];
  EXPECT_EQ(down.jump, "down");
  EXPECT_EQ(down.refined_by, "shooting");
  EXPECT_LT(down.orbit.eta_min, -4.0);
  EXPECT_EQ(up.jump, "up");
  EXPECT_GT(up.orbit.eta_min, -1.5);
  const FrequencyResponse below = FirstFoldFromBelow(0.018, 0.005, 0.95, 1.05);
  ASSERT_EQ(below.folds.size(), 1u) << below.BriefReport();
  EXPECT_NEAR(up.omega, below.folds[0].omega, 1e-8);
}

}  // namespace
}  // namespace hertzcont
