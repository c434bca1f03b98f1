#include "hertzcont/ode/steady_state.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "hertzcont/model/duffing_oscillator.h"
#include "hertzcont/model/hertz_contact.h"

namespace hertzcont {
namespace {

Vector V1(double x) { return Vector::Constant(1, x); }

TEST(SteadyStateOptions, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(SteadyStateOptions{}.IsValid(&why)) << why;
  SteadyStateOptions bad;
  bad.num_harmonics = 200;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_EQ(why, "num_harmonics = 200 must lie in [1, samples_per_period / 2)");
}

TEST(SteadyState, LinearOscillatorMatchesClosedFormFrf) {
  // x'' + 2 zeta x' + x = A cos(omega tau): X = A / sqrt((1 - w^2)^2 + (2 zeta w)^2), and the
  // response lags by atan2(2 zeta w, 1 - w^2). Steady-state tolerance 1e-9 and CVODE rtol 1e-11
  // bound the error well below 1e-8.
  const double zeta = 0.05, amplitude = 0.1;
  const DuffingOscillator model(zeta, 0.0);
  for (double omega : {0.5, 0.95, 1.3}) {
    const HarmonicLoad load{V1(0.0), V1(amplitude), omega};
    const PeriodicResponse r = FindSteadyState(model, load, V1(0.0), V1(0.0));
    ASSERT_TRUE(r.summary.converged()) << r.summary.BriefReport();
    const double x = amplitude / std::hypot(1 - omega * omega, 2 * zeta * omega);
    EXPECT_NEAR(r.q0_harmonics.Amplitude(1), x, 1e-8);
    EXPECT_NEAR(r.q0_max, x, 1e-8);   // located extrema, not the nearest sample
    EXPECT_NEAR(r.q0_min, -x, 1e-8);
    EXPECT_NEAR(r.q0_harmonics.mean, 0.0, 1e-9);
    // Phase relative to the forcing at the period start (an integer number of periods).
    const double lag = std::atan2(2 * zeta * omega, 1 - omega * omega);
    EXPECT_NEAR(std::remainder(r.q0_harmonics.Phase(1) - lag, 2 * M_PI), 0.0, 1e-7);
    EXPECT_LT(r.q0_harmonics.Amplitude(2), 1e-9);
  }
}

TEST(SteadyState, MeanContactLoadEqualsStaticLoadWithoutContactLoss) {
  // Averaging eta'' + f = 1 + sigma cos over a period of a periodic orbit gives mean(f) = 1.
  // The load is smooth here, so the sampled mean converges spectrally: the error is that of
  // the orbit itself (tolerance 1e-9).
  const HertzContact model(0.005);
  for (double omega : {0.9, 0.97, 1.05}) {
    const PeriodicResponse r =
        FindSteadyState(model, HertzContact::Load(0.013, omega), V1(0.0), V1(0.0));
    ASSERT_TRUE(r.summary.converged()) << r.summary.BriefReport();
    EXPECT_NEAR(r.force_harmonics.mean, 1.0, 1e-8);
    EXPECT_TRUE(r.switches.empty());
    EXPECT_GT(r.q0_min, kContactLossEta);
  }
}

TEST(SteadyState, MeanContactLoadEqualsStaticLoadWithContactLoss) {
  // The invariant holds through flights too. The load now jumps where the damping force
  // switches off and on (by 2 zeta |eta'|), and the uniform-sample mean of a jump of size J
  // errs by at most J / N: the tolerance is the sum of the jumps over N.
  const double zeta = 0.05;
  const HertzContact model(zeta);
  SteadyStateOptions options;
  options.samples_per_period = 4096;
  const PeriodicResponse r =
      FindSteadyState(model, HertzContact::Load(0.5, 0.8), V1(0.0), V1(0.0), options);
  ASSERT_TRUE(r.summary.converged()) << r.summary.BriefReport();
  ASSERT_EQ(r.switches.size(), 2u);  // one flight per period
  EXPECT_LT(r.q0_min, kContactLossEta);
  double jumps = 0.0;
  for (const SwitchEvent& e : r.switches) jumps += 2.0 * zeta * std::abs(e.v[0]);
  EXPECT_NEAR(r.force_harmonics.mean, 1.0, jumps / options.samples_per_period + 1e-8);
}

TEST(SteadyState, ReportsNonConvergence) {
  const HertzContact model(0.005);
  SteadyStateOptions options;
  options.max_periods = 3;
  const PeriodicResponse r =
      FindSteadyState(model, HertzContact::Load(0.013, 0.97), V1(0.0), V1(0.0), options);
  EXPECT_FALSE(r.summary.converged());
  EXPECT_EQ(r.summary.termination, SteadyStateTermination::kMaxPeriods);
  EXPECT_NE(r.summary.BriefReport().find("max periods"), std::string::npos);
  EXPECT_TRUE(r.tau.empty());  // nothing is analysed when it did not converge
}

TEST(SteadyState, RejectsUnforcedLoad) {
  const HertzContact model(0.005);
  EXPECT_THROW(FindSteadyState(model, HertzContact::Load(0.01, 0.0), V1(0.0), V1(0.0)),
               std::invalid_argument);
}

}  // namespace
}  // namespace hertzcont
