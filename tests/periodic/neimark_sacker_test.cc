// Neimark-Sacker bifurcations on the forced van der Pol oscillator
//   x'' - mu (1 - x^2) x' + x = F cos(omega tau),
// where frequency locking ends through a complex pair of multipliers. (The Hertz contact has
// none: with one degree of freedom and positive damping det M = exp(-2 zeta T_contact) < 1.)
// Checked by shooting against Hill's method (two methods), against first-order averaging
// (the paper-style asymptotics), and against CVODE runs on either side.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "hertzcont/model/van_der_pol_oscillator.h"
#include "hertzcont/ode/time_integrator.h"
#include "hertzcont/periodic/frequency_response.h"

namespace hertzcont {
namespace {

HarmonicLoad Forcing(double amplitude) {
  return HarmonicLoad{Vector::Zero(1), Vector::Constant(1, amplitude), 1.0};
}

std::vector<ResponseEvent> TorusEvents(const FrequencyResponse& r) {
  std::vector<ResponseEvent> out;
  for (const ResponseEvent& e : r.events) {
    if (e.type == "neimark-sacker") out.push_back(e);
  }
  return out;
}

FrequencyResponse Curve(double mu, PeriodicMethod method) {
  const VanDerPolOscillator model(mu);
  FrequencyResponseOptions options;
  options.method = method;
  options.omega_min = 0.8;
  options.omega_max = 1.2;
  return FrequencyResponseOf(model, Forcing(1.5 * mu), Vector::Zero(1), options);
}

// Averaging to first order in mu with F = gamma mu and omega^2 = 1 + mu Delta: the locked
// orbit x ~ R cos(omega tau - phi) satisfies R^2 [(1 - R^2/4)^2 + Delta^2] = gamma^2, and the
// slow flow's trace 1 - R^2/2 vanishes at R^2 = 2. So the tori are born at
// Delta^2 = gamma^2/2 - 1/4, with amplitude sqrt(2). (Folds need Delta^2 < 1/3, so at
// gamma = 1.5 the locking region is bounded by these two points alone.)
double AveragedTorusOmega(double mu, int side) {
  const double gamma = 1.5;
  return std::sqrt(1.0 + side * mu * std::sqrt(0.5 * gamma * gamma - 0.25));
}

TEST(NeimarkSacker, ShootingAndHillsMethodAgreeAndAveragingConvergesAtItsOrder) {
  // Measured: shooting and Hill agree to 1e-10 in omega; the averaging error is 8.3e-4, 2.0e-4
  // and 5.0e-5 below resonance at mu = 0.1, 0.05, 0.025 (7.4e-4, 1.9e-4, 4.8e-5 above):
  // O(mu^2), the first neglected order.
  double previous_error[2] = {0.0, 0.0};
  for (double mu : {0.1, 0.05, 0.025}) {
    const FrequencyResponse shooting = Curve(mu, PeriodicMethod::kShooting);
    const FrequencyResponse hill = Curve(mu, PeriodicMethod::kHarmonicBalance);
    ASSERT_TRUE(shooting.ok()) << shooting.BriefReport();
    ASSERT_TRUE(hill.ok()) << hill.BriefReport();
    EXPECT_TRUE(shooting.folds.empty());
    const auto a = TorusEvents(shooting), b = TorusEvents(hill);
    ASSERT_EQ(a.size(), 2u) << mu;
    ASSERT_EQ(b.size(), 2u) << mu;
    for (int i = 0; i < 2; ++i) {
      EXPECT_TRUE(a[i].located);
      EXPECT_NEAR(a[i].omega, b[i].omega, 1e-8);
      // The critical pair sits on the unit circle and is complex.
      ASSERT_GE(a[i].multipliers.size(), 2u);
      for (int k = 0; k < 2; ++k) {
        EXPECT_NEAR(std::abs(a[i].multipliers[k]), 1.0, 1e-8);
        EXPECT_GT(std::abs(a[i].multipliers[k].imag()), 0.5 * mu);
      }
      const double error = std::abs(a[i].omega - AveragedTorusOmega(mu, i == 0 ? -1 : 1));
      std::printf("mu = %.3f: torus at omega = %.10f, averaging off by %.2e, R = %.6f\n", mu,
                  a[i].omega, error, a[i].orbit.amp_h1);
      EXPECT_LT(error, 0.1 * mu * mu);
      EXPECT_NEAR(a[i].orbit.amp_h1, std::sqrt(2.0), mu * mu);
      if (previous_error[i] > 0.0) {
        EXPECT_NEAR(previous_error[i] / error, 4.0, 0.5);  // halving mu quarters it
      }
      previous_error[i] = error;
    }
    // Locked (stable) between the two, unstable outside.
    for (const ResponsePoint& p : shooting.points) {
      if (std::abs(p.omega - a[0].omega) < 1e-3 || std::abs(p.omega - a[1].omega) < 1e-3) continue;
      EXPECT_EQ(p.stable, p.omega > a[0].omega && p.omega < a[1].omega) << p.omega;
    }
  }
}

// Largest change of the stroboscopic state over the last `look` of `periods` forcing periods.
double StroboscopicDrift(double mu, double omega, int periods, int look) {
  const VanDerPolOscillator model(mu);
  HarmonicLoad load = Forcing(1.5 * mu);
  load.omega = omega;
  IntegratorOptions options;
  options.relative_tolerance = 1e-10;
  options.absolute_tolerance = 1e-12;
  TimeIntegrator integrator(model, load, options);
  integrator.Reset(0.0, Vector::Constant(1, 0.3), Vector::Zero(1));
  const double period = 2.0 * std::numbers::pi / omega;
  double drift = 0.0;
  Vector last(2);
  for (int k = 1; k <= periods; ++k) {
    EXPECT_NE(integrator.Advance(k * period), AdvanceStatus::kFailed);
    Vector x(2);
    x << integrator.state().q[0], integrator.state().v[0];
    if (k > periods - look) drift = std::max(drift, (x - last).norm());
    last = x;
  }
  return drift;
}

TEST(NeimarkSacker, CvodeLocksInsideAndDriftsOnATorusOutside) {
  // mu = 0.1: the tori are born at omega = 0.95125 and 1.04499. Inside, CVODE settles on the
  // periodic orbit (the stroboscopic map converges: measured drift 3.9e-9 over the last 20 of
  // 600 periods); outside it keeps turning on the invariant circle (drift 1.0-1.1: the
  // quasi-periodic beating of the free limit cycle against the forcing).
  const double mu = 0.1;
  EXPECT_LT(StroboscopicDrift(mu, 1.0, 600, 20), 1e-8);
  EXPECT_GT(StroboscopicDrift(mu, 0.93, 600, 20), 1e-2);
  EXPECT_GT(StroboscopicDrift(mu, 1.07, 600, 20), 1e-2);
}

}  // namespace
}  // namespace hertzcont
