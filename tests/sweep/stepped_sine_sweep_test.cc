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
}

}  // namespace
}  // namespace hertzcont
