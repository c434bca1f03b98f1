#include "hertzcont/sweep/stepped_sine_sweep.h"

#include <gtest/gtest.h>

#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/periodic/frequency_response.h"

namespace hertzcont {
namespace {

TEST(SteppedSineOptions, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(SteppedSineOptions{}.IsValid(&why)) << why;
  SteppedSineOptions bad;
  bad.steps = 1;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_EQ(why, "steps = 1 must be >= 2");
}

TEST(SteppedSineSweep, TimeIntegrationScansJumpWhereHarmonicBalanceFolds) {
  // Two independent methods: CVODE scans that follow one branch until it ends, and the folds
  // of the HB continuation. Each scan's jump must fall in the step that holds the fold.
  const double sigma = 0.013, zeta = 0.005;
  const FrequencyResponse hb = HertzFrequencyResponse(sigma, zeta, [] {
    FrequencyResponseOptions o;
    o.stability = false;
    return o;
  }());
  ASSERT_EQ(hb.folds.size(), 2u);
  const HertzContact model(zeta);
  const auto scan = [&](double from, double to, int steps) {
    SteppedSineOptions options;
    options.omega_start = from;
    options.omega_end = to;
    options.steps = steps;
    options.steady_state.tolerance = 1e-7;
    options.steady_state.samples_per_period = 64;
    return SteppedSineSweep(model, HertzContact::Load(sigma, 0.0), Vector::Zero(1),
                            Vector::Zero(1), options);
  };
  const SweepResult up = scan(0.976, 0.990, 8);  // steps of 2e-3
  ASSERT_TRUE(up.summary.converged) << up.summary.message;
  ASSERT_EQ(up.jumps.size(), 1u);
  EXPECT_GT(up.jumps[0].to, up.jumps[0].from);
  EXPECT_LT(up.jumps[0].previous_omega, hb.folds[1].omega);
  EXPECT_GT(up.jumps[0].omega, hb.folds[1].omega);

  const SweepResult down = scan(0.99, 0.95, 21);  // from the unique state above both folds
  ASSERT_TRUE(down.summary.converged) << down.summary.message;
  ASSERT_EQ(down.jumps.size(), 1u);
  EXPECT_LT(down.jumps[0].to, down.jumps[0].from);
  EXPECT_GT(down.jumps[0].previous_omega, hb.folds[0].omega);
  EXPECT_LT(down.jumps[0].omega, hb.folds[0].omega);

  // Coarse steps down the high-frequency flank, 1.06 to 0.99 in 5: ft_rms grows 1.5-2.7 fold
  // a step (0.074 ... 0.605), each step above the 25 % threshold, and no fold lies there
  // (HB: the folds are below 0.984). No jump: each step is within three times its
  // neighbours'.
  ASSERT_LT(hb.folds[1].omega, 0.99);
  const SweepResult flank = scan(1.06, 0.99, 5);
  ASSERT_TRUE(flank.summary.converged) << flank.summary.message;
  EXPECT_TRUE(flank.jumps.empty())
      << flank.jumps.size()
      << " jumps, the first at omega = " << (flank.jumps.empty() ? 0.0 : flank.jumps[0].omega);
  for (size_t k = 0; k + 1 < flank.points.size(); ++k) {
    EXPECT_GT(flank.points[k + 1].ft_rms, 1.25 * flank.points[k].ft_rms);  // steep indeed
  }
}

}  // namespace
}  // namespace hertzcont
