#include "hertzcont/periodic/shooting.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "hertzcont/continuation/continue.h"
#include "hertzcont/fourier/harmonic_analyzer.h"
#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/ode/steady_state.h"
#include "hertzcont/ode/time_integrator.h"
#include "hertzcont/periodic/frequency_response.h"
#include "hertzcont/periodic/harmonic_balance.h"
#include "hertzcont/periodic/multiple_shooting.h"

namespace hertzcont {
namespace {

// Central differences of the residual against the analytic Jacobians. The flow is computed
// at rtol 1e-13: its noise (event location, step selection) stays near 1e-12, so with
// h = 1e-4 the rounding part is ~1e-8 and the truncation part h^2 |R'''| ~ 1e-7.
void ExpectJacobiansMatch(const ContinuationProblem& shooting, const Vector& u, double lambda,
                          double tolerance) {
  Vector r, jl;
  Matrix j;
  ASSERT_TRUE(shooting.Evaluate(u, lambda, &r, &j, &jl));
  const double h = 1e-4;
  for (int i = 0; i < u.size(); ++i) {
    Vector up = u, um = u, rp, rm;
    up[i] += h;
    um[i] -= h;
    ASSERT_TRUE(shooting.Evaluate(up, lambda, &rp, nullptr, nullptr));
    ASSERT_TRUE(shooting.Evaluate(um, lambda, &rm, nullptr, nullptr));
    EXPECT_LT(((rp - rm) / (2 * h) - j.col(i)).lpNorm<Eigen::Infinity>(), tolerance) << "column " << i;
  }
  Vector rp, rm;
  ASSERT_TRUE(shooting.Evaluate(u, lambda + h, &rp, nullptr, nullptr));
  ASSERT_TRUE(shooting.Evaluate(u, lambda - h, &rm, nullptr, nullptr));
  EXPECT_LT(((rp - rm) / (2 * h) - jl).lpNorm<Eigen::Infinity>(), tolerance);
}

ShootingOptions Tight() {
  ShootingOptions o;
  o.integrator.relative_tolerance = 1e-13;
  o.integrator.absolute_tolerance = 1e-15;
  return o;
}

// The impacting orbit sigma = 0.5, omega = 0.8 (zeta = 0.05 in the model): CVODE's steady
// state at phase zero (NaN if it did not settle).
Vector ImpactingOrbitState(const HertzContact& model) {
  const PeriodicResponse steady =
      FindSteadyState(model, HertzContact::Load(0.5, 0.8), Vector::Zero(1), Vector::Zero(1));
  if (!steady.summary.converged()) return Vector::Constant(2, NAN);
  Vector x0(2);
  x0 << steady.start.q[0], steady.start.v[0];
  return x0;
}

TEST(ShootingOptions, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(ShootingOptions{}.IsValid(&why)) << why;
}

TEST(Shooting, SmoothJacobiansMatchFiniteDifferences) {
  const HertzContact model(0.005);
  Vector u(2);
  u << 0.2, 0.1;
  ExpectJacobiansMatch(Shooting(model, HertzContact::Load(0.013, 0.97), Tight()), u, 0.97, 1e-6);
  ExpectJacobiansMatch(Shooting(model, HertzContact::Load(1.0, 0.97), Tight(),
                                Shooting::Parameter::kForcingScale),
                       u, 0.013, 1e-6);
}

TEST(Shooting, SaltationCorrectedMonodromyMatchesFiniteDifferencesAcrossImpacts) {
  // An impacting orbit (one flight per period, starting in flight): without the saltation
  // matrices the monodromy is off by 2 zeta |eta'| terms, here O(0.1).
  const HertzContact model(0.05);
  const Vector u = ImpactingOrbitState(model);
  ASSERT_TRUE(u.allFinite());
  const Shooting shooting(model, HertzContact::Load(0.5, 0.8), Tight());
  ASSERT_EQ(shooting.Flow(u, 0.8).switches.size(), 2u);
  ExpectJacobiansMatch(shooting, u, 0.8, 1e-6);
  ExpectJacobiansMatch(Shooting(model, HertzContact::Load(1.0, 0.8), Tight(),
                                Shooting::Parameter::kForcingScale),
                       u, 0.5, 1e-6);
}

TEST(MultipleShooting, JacobiansMatchFiniteDifferencesAcrossImpacts) {
  // Three segments on the impacting orbit: each segment's monodromy with its saltation, the
  // cyclic -I blocks, and d/domega with the segment times moving with the period.
  const HertzContact model(0.05);
  const Vector x0 = ImpactingOrbitState(model);
  ASSERT_TRUE(x0.allFinite());
  const MultipleShooting omega(model, HertzContact::Load(0.5, 0.8), 3, Tight());
  const Vector u = omega.Spread(x0, 0.8) + Vector::Constant(6, 1e-3);  // off the orbit
  ExpectJacobiansMatch(omega, u, 0.8, 1e-6);
  ExpectJacobiansMatch(MultipleShooting(model, HertzContact::Load(1.0, 0.8), 3, Tight(),
                                        Shooting::Parameter::kForcingScale),
                       u, 0.5, 1e-6);
}

TEST(MultipleShooting, FindsTheSingleShootingOrbitAndItsMultipliers) {
  const HertzContact model(0.05);
  Vector x0 = ImpactingOrbitState(model);
  ASSERT_TRUE(x0.allFinite());
  const Shooting single(model, HertzContact::Load(0.5, 0.8));
  ASSERT_TRUE(SolveAtFixedLambda(single, 0.8, &x0));
  for (const int segments : {2, 5}) {
    const MultipleShooting multiple(model, HertzContact::Load(0.5, 0.8), segments);
    Vector u = multiple.Spread(x0, 0.8) + Vector::Constant(2 * segments, 0.01);
    ASSERT_TRUE(SolveAtFixedLambda(multiple, 0.8, &u)) << segments;
    // The same orbit, to the integrator's accuracy (rtol 1e-11).
    EXPECT_LT((u.head(2) - x0).lpNorm<Eigen::Infinity>(), 1e-8) << segments;
    const auto a = single.FloquetMultipliers(x0, 0.8), b = multiple.FloquetMultipliers(u, 0.8);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_LT(std::abs(a[i] - b[i]), 1e-8) << segments;
  }
}

TEST(MultipleShooting, BenchmarkCurveHasTheReferenceFolds) {
  // Through the same continuation driver, four segments per period: AUTO-07p's folds
  // (data/reference/public_checks.json) as single shooting finds them (7e-11 and 9e-12).
  FrequencyResponseOptions options;
  options.method = PeriodicMethod::kShooting;
  options.shooting_segments = 4;
  options.stability = false;
  const FrequencyResponse r = HertzFrequencyResponse(0.013, 0.005, options);
  ASSERT_TRUE(r.ok()) << r.BriefReport();
  ASSERT_EQ(r.folds.size(), 2u);
  EXPECT_NEAR(r.folds[0].omega, 0.956378235770, 1e-9);
  EXPECT_NEAR(r.folds[1].omega, 0.983393310361, 1e-9);
  EXPECT_EQ(r.points.front().harmonics.size(), 2);  // reported by the section's state
}

// The impacting orbit by shooting at rtol 1e-13, analysed (its summary not converged if
// shooting failed).
PeriodicResponse ImpactingOrbitByShooting(const HertzContact& model) {
  Vector x0 = ImpactingOrbitState(model);
  const Shooting shooting(model, HertzContact::Load(0.5, 0.8), Tight());
  if (!x0.allFinite() || !SolveAtFixedLambda(shooting, 0.8, &x0)) return PeriodicResponse{};
  return shooting.Analyse(x0, 0.8);
}

// The impacting orbit by harmonic balance at fixed H (omega = 0.8), Newton from shooting's
// orbit `exact` (its harmonics), summarised.
OrbitSummary ImpactingOrbitByHarmonicBalance(const HertzContact& model,
                                             const PeriodicResponse& exact, int harmonics) {
  HarmonicBalanceOptions h;
  h.harmonics = harmonics;
  h.max_harmonics = std::max(128, harmonics);
  h.adaptive = false;
  h.hill_harmonics = 0;
  h.samples_per_harmonic = 8;
  const HarmonicBalance hb(model, HertzContact::Load(0.5, 0.0), h);
  Vector u = Vector::Zero(hb.num_unknowns());
  const Harmonics& c = exact.q0_harmonics;
  u[0] = c.mean;
  for (int k = 1; k <= std::min(harmonics, c.num_harmonics()); ++k) {
    u[2 * k - 1] = c.cosine[static_cast<size_t>(k - 1)];
    u[2 * k] = c.sine[static_cast<size_t>(k - 1)];
  }
  EXPECT_TRUE(SolveAtFixedLambda(hb, 0.8, &u)) << harmonics;
  return hb.Summarize(u, 0.8);
}

TEST(Shooting, ImpactingOrbitMatchesALongCvodeRun) {
  // Newton on the period map from a rough guess against the steady state CVODE reaches by
  // integrating hundreds of periods (tolerance 1e-10): they must agree to 1e-8.
  const HertzContact model(0.05);
  SteadyStateOptions steady_options;
  steady_options.tolerance = 1e-10;
  const PeriodicResponse steady = FindSteadyState(model, HertzContact::Load(0.5, 0.8),
                                                  Vector::Zero(1), Vector::Zero(1), steady_options);
  ASSERT_TRUE(steady.summary.converged());
  const Shooting shooting(model, HertzContact::Load(0.5, 0.8));
  Vector u(2);
  u << steady.start.q[0] + 0.05, steady.start.v[0] - 0.05;
  ASSERT_TRUE(SolveAtFixedLambda(shooting, 0.8, &u));
  EXPECT_NEAR(u[0], steady.start.q[0], 1e-8);
  EXPECT_NEAR(u[1], steady.start.v[0], 1e-8);
  // Stable (CVODE settled on it): all multipliers inside the unit circle.
  EXPECT_LT(std::abs(shooting.FloquetMultipliers(u, 0.8).front()), 1.0);
}

TEST(Shooting, AnotherSectionGivesTheSameOrbitAndMultipliers) {
  // The impacting orbit above from a section a third of a period on: its state there must be
  // where the phase-zero orbit's flow arrives, and the multipliers (eigenvalues of conjugate
  // monodromies) the same, both to the integrator's accuracy (rtol 1e-11; measured ~1e-10).
  const HertzContact model(0.05);
  const double omega = 0.8;
  const Shooting at_zero(model, HertzContact::Load(0.5, omega));
  const PeriodicResponse steady = FindSteadyState(model, HertzContact::Load(0.5, omega),
                                                  Vector::Zero(1), Vector::Zero(1));
  ASSERT_TRUE(steady.summary.converged());
  Vector u(2);
  u << steady.start.q[0], steady.start.v[0];
  ASSERT_TRUE(SolveAtFixedLambda(at_zero, omega, &u));
  ASSERT_FALSE(at_zero.FlowTo(u, omega, 1.0, 0.0).switches.empty());  // it does impact
  ShootingOptions later;
  later.section_time = 2.0 * std::numbers::pi / omega / 3.0;
  const Shooting at_third(model, HertzContact::Load(0.5, omega), later);
  const Vector arrival = at_zero.FlowTo(u, omega, 1.0, later.section_time).end;
  Vector w = arrival + Vector::Constant(2, 0.02);
  ASSERT_TRUE(SolveAtFixedLambda(at_third, omega, &w));
  EXPECT_LT((w - arrival).lpNorm<Eigen::Infinity>(), 1e-8);
  const auto m0 = at_zero.FloquetMultipliers(u, omega);
  const auto m1 = at_third.FloquetMultipliers(w, omega);
  ASSERT_EQ(m0.size(), m1.size());
  for (size_t i = 0; i < m0.size(); ++i) EXPECT_LT(std::abs(m0[i] - m1[i]), 1e-8);
  // The orbit's extrema do not depend on where it is cut either.
  EXPECT_NEAR(at_zero.Analyse(u, omega).q0_min, at_third.Analyse(w, omega).q0_min, 1e-8);
}

TEST(Shooting, HarmonicBalanceConvergesOnlyAlgebraicallyOnAnImpactingOrbit) {
  // The impacting orbit by shooting (rtol 1e-13) against HB at fixed H. At separation the
  // contact's damping force drops from 2 zeta |eta'| to zero, a jump: the orbit's harmonics
  // decay like k^-3, algebraically. Measured, largest of the eta_min and eta_max errors:
  // 2.6e-5 (H = 32), 2.4e-6 (64), 5.1e-7 (128), 8.5e-8 (256), an order of 2.75 over
  // 32 -> 256 (spectral convergence would be orders of magnitude faster). Sampling the
  // switched damping force itself, whose samples jump as the orbit moves, had held the
  // errors at 1.8e-3 (32) and 1.1e-4 (256), an order of 1.35; the clamped eta's derivative
  // (HarmonicBalance: DampingOnlyInContact) is continuous.
  const HertzContact model(0.05);
  const PeriodicResponse exact = ImpactingOrbitByShooting(model);
  ASSERT_TRUE(exact.summary.converged());
  const auto error_at = [&](int harmonics) {
    const OrbitSummary s = ImpactingOrbitByHarmonicBalance(model, exact, harmonics);
    return std::max(std::abs(s.eta_min - exact.q0_min), std::abs(s.eta_max - exact.q0_max));
  };
  const double coarse = error_at(32), fine = error_at(256);
  const double order = std::log2(coarse / fine) / 3.0;
  std::printf("HB on an impacting orbit: error %.3e at H = 32, %.3e at H = 256, order %.2f\n",
              coarse, fine, order);
  EXPECT_GT(order, 2.0);
  EXPECT_LT(order, 4.0);
  EXPECT_LT(fine, 1e-6);
  EXPECT_GT(fine, 1e-9);  // far from the 1e-8 of smooth orbits at H ~ 20
}

TEST(Shooting, ContactLoadOfAnImpactingOrbitIsIntegratedAcrossItsSwitches) {
  // The load jumps at each switch (the damping force 2 zeta eta' at impact, zero in flight):
  // the uniform samples' mean and rms are only O(1/N) accurate there. Both methods integrate
  // the load piecewise between the switches instead. Checked against a conserved quantity
  // (the load's mean is the static load, 1, on any periodic orbit) and against each other.
  const HertzContact model(0.05);
  const PeriodicResponse exact = ImpactingOrbitByShooting(model);
  ASSERT_TRUE(exact.summary.converged());
  ASSERT_FALSE(exact.switches.empty());
  double sampled_mean = 0.0;
  for (double f : exact.force0) sampled_mean += f;
  sampled_mean /= static_cast<double>(exact.force0.size());
  // Measured: 5e-12 off (the integrator's rtol 1e-13), against the 256 samples' 5.8e-4.
  EXPECT_NEAR(exact.force_harmonics.mean, 1.0, 1e-9);
  EXPECT_GT(std::abs(sampled_mean - 1.0), 1e-4);  // what the samples alone would give
  // Harmonic balance's load converges to shooting's as its orbit does (algebraically, test
  // above): ft_rms off by 1.8e-6, 9.7e-7, 1.3e-7 and 2.6e-9 at H = 32, 64, 128 and 256, its
  // mean by 6.9e-7 ... 9e-10. Before, both summed uniform samples, and their ft_rms stayed
  // 2e-5 apart on an impacting orbit of sigma = 0.018, zeta = 0.005 whatever H.
  const OrbitSummary coarse = ImpactingOrbitByHarmonicBalance(model, exact, 32);
  const OrbitSummary fine = ImpactingOrbitByHarmonicBalance(model, exact, 256);
  const double coarse_error = std::abs(coarse.ft_rms - exact.force_harmonics.rms_fluctuation);
  const double fine_error = std::abs(fine.ft_rms - exact.force_harmonics.rms_fluctuation);
  std::printf("HB's ft_rms on an impacting orbit: error %.2e at H = 32, %.2e at H = 256\n",
              coarse_error, fine_error);
  EXPECT_LT(fine_error, 2e-8);
  EXPECT_GT(coarse_error, 100.0 * fine_error);
  EXPECT_NEAR(fine.mean_load, 1.0, 1e-8);
}

TEST(Shooting, FoldsAndMultipliersAgreeWithHarmonicBalance) {
  // Smooth regime, the benchmark curve: the same continuation driver on the period map.
  const double sigma = 0.013, zeta = 0.005;
  const HertzContact model(zeta);
  Shooting shooting(model, HertzContact::Load(sigma, 0.0));
  ContinuationOptions continuation;
  continuation.lambda_min = 0.9;
  continuation.lambda_max = 1.02;
  const Branch branch = Continue(shooting, Vector::Zero(2), 0.9, continuation);
  ASSERT_TRUE(branch.summary.ok()) << branch.summary.BriefReport();
  std::vector<double> folds;
  for (const Event& e : branch.events) {
    if (e.type == EventType::kFold) folds.push_back(e.point.lambda);
  }
  ASSERT_EQ(folds.size(), 2u);
  std::sort(folds.begin(), folds.end());
  FrequencyResponseOptions hb_options;
  hb_options.stability = false;
  const FrequencyResponse hb = HertzFrequencyResponse(sigma, zeta, hb_options);
  ASSERT_EQ(hb.folds.size(), 2u);
  // Measured 7e-11: shooting's accuracy is CVODE's (rtol 1e-11) amplified near the fold.
  EXPECT_NEAR(folds[0], hb.folds[0].omega, 1e-8);
  EXPECT_NEAR(folds[1], hb.folds[1].omega, 1e-8);
  // Floquet multipliers at the branch points (all three branches) against Hill's method on
  // the HB orbit at the same omega. HB starts from the shooting orbit's own harmonics (one
  // period sampled by CVODE, analysed by FFTW) and is solved by Newton at that omega.
  HarmonicBalanceOptions options;
  options.harmonics = 24;
  options.adaptive = false;
  options.hill_harmonics = 24;
  const HarmonicBalance harmonic(model, HertzContact::Load(sigma, 0.0), options);
  const HarmonicAnalyzer analyzer(64);
  int compared = 0;
  for (size_t i = 0; i < branch.points.size(); i += 3) {
    const BranchPoint& p = branch.points[i];
    const double period = 2 * std::numbers::pi / p.lambda;
    TimeIntegrator integrator(model, HertzContact::Load(sigma, p.lambda));
    integrator.Reset(0.0, p.u.head(1), p.u.tail(1));
    std::vector<double> samples(64);
    for (int j = 0; j < 64; ++j) {
      if (j > 0) integrator.Advance(j * period / 64);
      samples[static_cast<size_t>(j)] = integrator.state().q[0];
    }
    const Harmonics h = analyzer.Analyze(samples, 24);
    Vector u = Vector::Zero(harmonic.num_unknowns());
    u[0] = h.mean;
    for (int k = 1; k <= 24; ++k) {
      u[2 * k - 1] = h.cosine[static_cast<size_t>(k - 1)];
      u[2 * k] = h.sine[static_cast<size_t>(k - 1)];
    }
    ASSERT_TRUE(SolveAtFixedLambda(harmonic, p.lambda, &u)) << p.lambda;
    const auto exponents = harmonic.FloquetExponents(u, p.lambda);
    std::vector<std::complex<double>> hill{std::exp(exponents[0] * period),
                                           std::exp(exponents[1] * period)};
    std::sort(hill.begin(), hill.end(),
              [](const auto& x, const auto& y) { return std::abs(x) > std::abs(y); });
    const auto multipliers = shooting.FloquetMultipliers(p.u, p.lambda);
    ASSERT_EQ(multipliers.size(), 2u);
    // Shooting's monodromy is CVODE's (rtol 1e-11), Hill's is converged in 24 harmonics away
    // from grazing (docs/validation.md: 6e-11 against CVODE): 1e-6 leaves a wide margin.
    EXPECT_NEAR(std::abs(hill[0]), std::abs(multipliers[0]), 1e-6) << p.lambda;
    EXPECT_NEAR((hill[0] + hill[1]).real(), (multipliers[0] + multipliers[1]).real(), 1e-6) << p.lambda;
    // Liouville: the product of the multipliers is exp(-2 zeta T) in contact.
    EXPECT_NEAR(std::abs(multipliers[0] * multipliers[1]), std::exp(-2 * zeta * period), 1e-9);
    ++compared;
  }
  EXPECT_GE(compared, 5);
}

TEST(Shooting, FrequencyResponseByShootingFindsTheHarmonicBalanceFolds) {
  // The same frequency-response layer on the period map: folds, jump labels and stability
  // against harmonic balance. Fold states are less accurate by shooting (the tangent comes
  // from a CVODE monodromy good to ~1e-9, and the state moves at first order in the fold's
  // arclength error): 1e-6 there, measured 8e-8.
  FrequencyResponseOptions shooting;
  shooting.method = PeriodicMethod::kShooting;
  const FrequencyResponse s = HertzFrequencyResponse(0.013, 0.005, shooting);
  FrequencyResponseOptions hb_options;
  hb_options.stability = false;
  const FrequencyResponse hb = HertzFrequencyResponse(0.013, 0.005, hb_options);
  ASSERT_EQ(s.folds.size(), 2u) << s.BriefReport();
  ASSERT_EQ(hb.folds.size(), 2u);
  for (int f = 0; f < 2; ++f) {
    EXPECT_EQ(s.folds[f].jump, hb.folds[f].jump);
    EXPECT_NEAR(s.folds[f].omega, hb.folds[f].omega, 1e-9);
    EXPECT_NEAR(s.folds[f].orbit.eta_min, hb.folds[f].orbit.eta_min, 1e-6);
    EXPECT_NEAR(s.folds[f].orbit.eta_max, hb.folds[f].orbit.eta_max, 1e-6);
  }
  int unstable = 0;
  for (const ResponsePoint& p : s.points) {
    ASSERT_EQ(p.multipliers.size(), 2u);
    unstable += !p.stable;
    EXPECT_NEAR(p.orbit.mean_load, 1.0, 1e-6);  // sampled at 256 points, smooth load
  }
  EXPECT_GT(unstable, 0);
}

TEST(Shooting, LocatesTheGrazingPointsOfAnImpactingCurve) {
  // The paper's rig (sigma = 0.02546, zeta = 0.00863): the resonant branch loses contact
  // between two grazing orbits. Each located grazing orbit must touch zero compression
  // (eta_min = -3/2, checked by analysing its period afresh) and lie near harmonic balance's
  // grazing point, which is the less accurate of the two there (truncation near grazing:
  // measured 3.7e-8 apart).
  const double sigma = 0.0254558441227157, zeta = 0.0086333360033677;
  FrequencyResponseOptions options;
  options.method = PeriodicMethod::kShooting;
  options.stability = false;
  options.omega_min = 0.9;
  options.omega_max = 1.0;
  const FrequencyResponse s = HertzFrequencyResponse(sigma, zeta, options);
  ASSERT_EQ(s.grazing.size(), 2u) << s.BriefReport();
  FrequencyResponseOptions hb_options = options;
  hb_options.method = PeriodicMethod::kHarmonicBalance;
  const FrequencyResponse hb = HertzFrequencyResponse(sigma, zeta, hb_options);
  ASSERT_EQ(hb.grazing.size(), 2u);
  for (size_t g = 0; g < 2; ++g) {
    EXPECT_TRUE(s.grazing[g].located);
    EXPECT_NEAR(s.grazing[g].orbit.eta_min, -1.5, 1e-8);
    const auto nearest = std::min_element(hb.grazing.begin(), hb.grazing.end(), [&](const auto& a, const auto& b) {
      return std::abs(a.omega - s.grazing[g].omega) < std::abs(b.omega - s.grazing[g].omega);
    });
    EXPECT_NEAR(nearest->omega, s.grazing[g].omega, 1e-6);
  }
  // The jump-down fold's orbit loses contact. Both locate it; harmonic balance to its
  // truncation's accuracy there (measured 5.0e-7 from shooting's). With the switched damping
  // force sampled as it was, its branch had been cut twice by the hyperplanes that locate the
  // fold (the fold test jumping between +-1e-4): reported unlocated, 1.1e-4 away.
  ASSERT_EQ(s.folds.size(), 2u);
  ASSERT_EQ(hb.folds.size(), 2u);
  const auto fold = [](const FrequencyResponse& r, const std::string& jump) {
    const auto f = std::find_if(r.folds.begin(), r.folds.end(),
                                [&](const auto& e) { return e.jump == jump; });
    if (f == r.folds.end()) throw std::runtime_error("no jump-" + jump + " fold");
    return *f;
  };
  EXPECT_TRUE(fold(s, "down").located);
  EXPECT_TRUE(fold(hb, "down").located);
  EXPECT_NEAR(fold(hb, "down").omega, fold(s, "down").omega, 2e-6);
  std::printf("jump-down fold: shooting %.12f, harmonic balance %.12f\n", fold(s, "down").omega,
              fold(hb, "down").omega);
  // The jump up, in contact: smooth, located by both, the same to 1e-12 (docs/validation.md).
  EXPECT_TRUE(fold(s, "up").located);
  EXPECT_TRUE(fold(hb, "up").located);
  EXPECT_NEAR(fold(hb, "up").omega, fold(s, "up").omega, 1e-9);

  // Refined by shooting, harmonic balance's jump-down fold is located on a second shooting
  // branch, started from harmonic balance's curve: independent of the first but for the
  // integrator. The two agree to the shooting folds' noise in omega (measured 1e-11; the
  // strongly impacting fold's test allows 1e-8). The orbit there is first order in where
  // along the branch the fold was located, omega only second: the shooting folds' eta_min
  // spread by 1.1e-7 across four runs (other windows, other starts), so 1e-6.
  FrequencyResponseOptions refine_options = hb_options;
  refine_options.refine_folds_by_shooting = true;
  const FrequencyResponse refined = HertzFrequencyResponse(sigma, zeta, refine_options);
  ASSERT_EQ(refined.folds.size(), 2u);
  const ResponseEvent down = fold(refined, "down");
  EXPECT_TRUE(down.located);
  EXPECT_EQ(down.refined_by, "shooting");
  EXPECT_EQ(down.unrefined_omega, fold(hb, "down").omega);
  EXPECT_NEAR(down.omega, fold(s, "down").omega, 1e-8);
  EXPECT_NEAR(down.orbit.eta_min, fold(s, "down").orbit.eta_min, 1e-6);
  EXPECT_NEAR(down.orbit.ft_rms, fold(s, "down").orbit.ft_rms, 1e-6);
  EXPECT_EQ(down.state.size(), 2);  // shooting's (eta, eta') at phase zero
  // The jump up keeps contact: harmonic balance's own fold, untouched.
  EXPECT_TRUE(fold(refined, "up").refined_by.empty());
  EXPECT_EQ(fold(refined, "up").omega, fold(hb, "up").omega);
  // The curve itself is harmonic balance's, point for point.
  ASSERT_EQ(refined.points.size(), hb.points.size());
  for (size_t i = 0; i < hb.points.size(); ++i)
    EXPECT_EQ(refined.points[i].omega, hb.points[i].omega);
}

TEST(Shooting, TracesAStronglyImpactingResonanceDownToItsJumpDownFold) {
  // sigma = 0.018, zeta = 0.005: the resonance bends far left and its orbits fly for up to
  // 54 % of the period. Shooting's residual there carries the integrator's noise amplified
  // ~100-fold (the corrector once stalled at omega = 0.728 on it). The whole curve must come
  // through, with both folds located.
  FrequencyResponseOptions options;
  options.method = PeriodicMethod::kShooting;
  options.omega_min = 0.6;
  options.omega_max = 1.1;
  const FrequencyResponse r = HertzFrequencyResponse(0.018, 0.005, options);
  ASSERT_TRUE(r.ok()) << r.BriefReport();
  ASSERT_EQ(r.folds.size(), 2u);
  EXPECT_TRUE(r.folds[0].located);
  EXPECT_TRUE(r.folds[1].located);
  EXPECT_EQ(r.folds[0].jump, "down");
  EXPECT_LT(r.folds[0].orbit.eta_min, -4.0);  // deep in flight
  // Independent check of the impacting branch below omega = 0.785, where a stepped-sine scan
  // had left it early: CVODE from a perturbed state settles on each stable orbit (measured
  // within 2.1e-8; FindSteadyState stops at an estimated distance of 1e-7).
  const HertzContact model(0.005);
  int checked = 0;
  for (const ResponsePoint& p : r.points) {
    if (!p.stable || p.orbit.min_gap > 0.0 || p.omega > 0.785 || checked >= 3) continue;
    // Next to the fold the stable orbit's basin shrinks to nothing (like sqrt(omega -
    // omega_fold)): at 5e-5 above it the perturbation below sent CVODE to the small orbit.
    if (std::abs(p.omega - r.folds[0].omega) < 2e-3) continue;
    Vector q(1), v(1);
    q << p.harmonics[0] + 1e-3;
    v << p.harmonics[1] - 1e-3;
    const PeriodicResponse s = FindSteadyState(model, HertzContact::Load(0.018, p.omega), q, v);
    ASSERT_TRUE(s.summary.converged()) << p.omega;
    EXPECT_NEAR(s.q0_min, p.orbit.eta_min, 1e-7) << p.omega;
    EXPECT_NEAR(s.q0_max, p.orbit.eta_max, 1e-7) << p.omega;
    ++checked;
  }
  EXPECT_EQ(checked, 3);
  // From above, the jump-down fold is reached from the other side. Its location may stop
  // short of the tolerance on the noisy residual; the best corrected point, an end of the
  // step across the fold, is reported then, unlocated: omega is stationary there, so that
  // end lies close in omega (measured 3e-9 apart when located, 1.0e-6 when not, depending
  // on where the steps fall, which rounding alone can move).
  options.from_above = true;
  const FrequencyResponse down = HertzFrequencyResponse(0.018, 0.005, options);
  ASSERT_TRUE(down.ok()) << down.BriefReport();
  ASSERT_EQ(down.folds.size(), 2u);
  EXPECT_NEAR(down.folds[0].omega, r.folds[0].omega, down.folds[0].located ? 1e-8 : 1e-5);
  EXPECT_NEAR(down.folds[1].omega, r.folds[1].omega, 1e-9);
}

std::vector<const ResponseEvent*> Doublings(const FrequencyResponse& r) {
  std::vector<const ResponseEvent*> out;
  for (const ResponseEvent& e : r.events) {
    if (e.type == "period-doubling") out.push_back(&e);
  }
  return out;
}

// The orbits of a light-damped resonance that fly far (eta from -12 to 4 at omega = 0.503):
// the integrator's error reaches the residual at about 500 rtol, and the inverse Jacobian
// amplifies it about 100-fold in Newton's steps.
constexpr double kFarFlightSigma = 0.008, kFarFlightZeta = 0.002;

// Noise of the residual's first component along omega at fixed u: the rms of fourth
// differences over 21 omegas 2e-6 apart (they cancel the smooth part's cubic; a fourth
// difference of independent noise has 70 times its variance).
double ResidualNoise(const Shooting& shooting, const Vector& u, double omega) {
  std::vector<double> r;
  for (int k = 0; k < 21; ++k) {
    Vector residual;
    EXPECT_TRUE(shooting.Evaluate(u, omega + 2e-6 * k, &residual, nullptr, nullptr));
    r.push_back(residual[0]);
  }
  double sum = 0.0;
  for (size_t k = 2; k + 2 < r.size(); ++k) {
    const double d = r[k + 2] - 4.0 * r[k + 1] + 6.0 * r[k] - 4.0 * r[k - 1] + r[k - 2];
    sum += d * d;
  }
  return std::sqrt(sum / static_cast<double>(r.size() - 4) / 70.0);
}

TEST(Shooting, ResidualNoiseOfFarFlightsShrinksWithTheIntegratorTolerance) {
  // The premise of FrequencyResponseOf's retry at a finer tolerance. Measured: 5.6e-9 at
  // rtol 1e-11, 7.3e-10 at 1e-12 (7.6x less), against 1e-9 x |u| for Newton's tolerance.
  const HertzContact model(kFarFlightZeta);
  const Vector u = (Vector(2) << -5.744318, 3.602335).finished();
  double noise[2];
  for (int i = 0; i < 2; ++i) {
    ShootingOptions options;
    options.integrator.relative_tolerance = i == 0 ? 1e-11 : 1e-12;
    options.integrator.absolute_tolerance = 1e-2 * options.integrator.relative_tolerance;
    const Shooting shooting(model, HertzContact::Load(kFarFlightSigma, 0.0), options);
    noise[i] = ResidualNoise(shooting, u, 0.5027814617);
  }
  EXPECT_GT(noise[0], 100.0 * 1e-11);
  EXPECT_LT(noise[1], 0.25 * noise[0]);
}

TEST(Shooting, ACorrectorFailureAtTheIntegratorsNoiseIsRetriedFiner) {
  // `hertzcont frf --sigma 0.008 --zeta 0.002 --omega-min 0.5 --omega-max 1.3` (steps up to
  // 0.1, with stability): at rtol 1e-11 the corrector failed at the smallest step at
  // omega = 0.50278 on the far-flying branch. Retried at 1e-12 it reaches omega = 0.5.
  FrequencyResponseOptions options;
  options.method = PeriodicMethod::kShooting;
  options.omega_min = 0.5;
  options.omega_max = 1.3;
  options.continuation.max_step = 0.1;
  options.continuation.initial_step = std::min(options.continuation.initial_step, 0.1);
  const FrequencyResponse r = HertzFrequencyResponse(kFarFlightSigma, kFarFlightZeta, options);
  ASSERT_TRUE(r.ok()) << r.BriefReport();
  EXPECT_LE(r.shooting_relative_tolerance, options.shooting.integrator.relative_tolerance);
  ASSERT_FALSE(r.points.empty());
  const ResponsePoint& last = r.points.back();
  EXPECT_LT(last.omega, 0.501);         // within a step of the bound
  EXPECT_LT(last.orbit.eta_min, -7.0);  // the far-flying branch
  // Its orbit is periodic to 3e-8 when integrated again at rtol 1e-13 (measured: 3.8e-9): 40
  // times the residual's noise at rtol 1e-12, where it was solved.
  ShootingOptions fine;
  fine.integrator.relative_tolerance = 1e-13;
  fine.integrator.absolute_tolerance = 1e-15;
  const HertzContact model(kFarFlightZeta);
  const Shooting shooting(model, HertzContact::Load(kFarFlightSigma, 0.0), fine);
  Vector residual;
  ASSERT_TRUE(shooting.Evaluate(last.harmonics, last.omega, &residual, nullptr, nullptr));
  EXPECT_LT(residual.norm(), 3e-8);
}

TEST(Shooting, DefaultStepsDoNotJumpOverTheSubharmonicTongue) {
  // On [1.9, 2.1] with default steps the run used to go from 1.957 to 2.034 in one step,
  // across both doublings of the 0.055-wide tongue, and report none. The monitor guard
  // shortens the steps while det(M + I) heads for zero (measured: both found, 9 points).
  FrequencyResponseOptions options;
  options.method = PeriodicMethod::kShooting;
  options.omega_min = 1.9;
  options.omega_max = 2.1;
  const FrequencyResponse r = HertzFrequencyResponse(0.6, 0.01, options);
  ASSERT_TRUE(r.ok()) << r.BriefReport();
  const auto doublings = Doublings(r);
  ASSERT_EQ(doublings.size(), 2u);
  EXPECT_NEAR(doublings[0]->omega, 1.968733484, 1e-8);  // as on the finely stepped curve below
  EXPECT_NEAR(doublings[1]->omega, 2.023187559, 1e-8);
  // Harmonic balance, with default steps too: its stability monitor (the largest real part)
  // stays at -zeta while the multiplier pair closes on -1, and 5 steps went across the
  // tongue unseen; its prod (1 + multiplier) monitor heads for zero there, as det(M + I)
  // does. Both methods must put the doublings at the same place (measured: 2e-13 apart),
  // with the orbit unstable exactly between them.
  FrequencyResponseOptions hb_options = options;
  hb_options.method = PeriodicMethod::kHarmonicBalance;
  const FrequencyResponse hb = HertzFrequencyResponse(0.6, 0.01, hb_options);
  ASSERT_TRUE(hb.ok()) << hb.BriefReport();
  const auto hb_doublings = Doublings(hb);
  ASSERT_EQ(hb_doublings.size(), 2u) << hb.BriefReport();
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(hb_doublings[i]->omega, doublings[i]->omega, 2e-9);
  for (const ResponsePoint& p : hb.points) {
    EXPECT_EQ(p.stable, p.omega < hb_doublings[0]->omega || p.omega > hb_doublings[1]->omega)
        << p.omega;
  }
  options.continuation.guard_monitors = false;
  const FrequencyResponse unguided = HertzFrequencyResponse(0.6, 0.01, options);
  EXPECT_TRUE(std::none_of(unguided.events.begin(), unguided.events.end(),
                           [](const ResponseEvent& e) { return e.type == "period-doubling"; }));
}

// The 1:2 subharmonic tongue of the period-1 orbit near omega = 2 (sigma = 0.6, zeta = 0.01,
// no contact loss): the orbit's multiplier passes through -1 twice.
FrequencyResponse TongueCurve(PeriodicMethod method) {
  FrequencyResponseOptions options;
  options.method = method;
  options.omega_min = 1.6;
  options.omega_max = 2.4;
  // The tongue is ~0.055 wide: steps must not jump over it (both ends would look stable).
  options.continuation.max_step = 0.02;
  return HertzFrequencyResponse(0.6, 0.01, options);
}

TEST(PeriodDoubling, IsABranchPointOfTheTwoPeriodMap) {
  // As fixed points of P^2 the period-1 orbits meet the period-2 branch at each doubling (a
  // pitchfork): the bordered determinant's sign changes there, which the driver locates as a
  // branch point, independently of the det(M + I) monitor that finds the doublings of P
  // (1.968733484 and 2.023187559, to 1e-11 by both methods). On the toy transcritical
  // problem (continue_test) the same location reaches the 1e-9 bracket.
  FrequencyResponseOptions options;
  options.method = PeriodicMethod::kShooting;
  options.shooting.periods = 2;
  options.stability = false;
  options.omega_min = 2.0;
  options.omega_max = 2.05;
  options.continuation.max_step = 0.02;
  const FrequencyResponse r = HertzFrequencyResponse(0.6, 0.01, options);
  ASSERT_TRUE(r.ok()) << r.BriefReport();
  int branch_points = 0;
  for (const ResponseEvent& e : r.events) {
    if (e.type != "branch-point") continue;
    ++branch_points;
    std::printf("branch point at %.12f (bracket %.2e, located %d)\n", e.omega, e.bracket, e.located);
    // Bisection stops where the correctors fail: near a pitchfork the hyperplane also cuts the
    // period-2 branch, and shooting's residual noise (~1e-10) swamps the nearly singular
    // system within ~4e-5 of it (measured bracket 7.8e-5, so reported unlocated). Inverse
    // quadratic interpolation of t . w over the last three corrections still puts it 9e-9
    // from the doubling.
    // With the Taylor-series flows the bisection went on to a 1.5e-7 bracket, 3.8e-8 from
    // the doubling: within the bracket it reports.
    EXPECT_LT(e.bracket, 1e-3);
    EXPECT_NEAR(e.omega, 2.023187559, std::max(2e-8, 0.5 * e.bracket));
    // P^2 has the multiplier +1 there (P's -1, squared).
    ASSERT_FALSE(e.multipliers.empty());
    EXPECT_NEAR(std::abs(e.multipliers.front()), 1.0, 1e-6);
  }
  EXPECT_EQ(branch_points, 1);
  EXPECT_TRUE(r.folds.empty());
}

// The period-2 branch born at a doubling of TongueCurve, by shooting on [omega_min, 2.2].
FrequencyResponse DoubledBranch(const ResponseEvent& doubling, double omega_min) {
  FrequencyResponseOptions options;
  options.method = PeriodicMethod::kShooting;
  options.omega_min = omega_min;
  options.omega_max = 2.2;
  options.continuation.max_step = 0.02;
  return HertzPeriodDoubledBranch(0.6, 0.01, doubling, options);
}

TEST(PeriodDoubling, ShootingAndHillsMethodLocateTheSameTongue) {
  const FrequencyResponse shooting = TongueCurve(PeriodicMethod::kShooting);
  const FrequencyResponse hill = TongueCurve(PeriodicMethod::kHarmonicBalance);
  ASSERT_TRUE(shooting.ok() && hill.ok());
  const auto a = Doublings(shooting), b = Doublings(hill);
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    // Two independent stability computations (CVODE monodromy with det(M + I) as the test
    // function; Hill's quadratic eigenproblem on the HB Jacobian): measured 1e-11 apart.
    EXPECT_NEAR(a[i]->omega, b[i]->omega, 1e-8);
    for (const ResponseEvent* e : {a[i], b[i]}) {
      ASSERT_FALSE(e->multipliers.empty());
      const std::complex<double> critical = e->multipliers.front();
      EXPECT_NEAR(critical.real(), -1.0, 1e-8) << e->omega;
      EXPECT_NEAR(critical.imag(), 0.0, 1e-8);
      // Liouville: in contact throughout, mu1 mu2 = exp(-2 zeta T).
      const double product = std::abs(e->multipliers[0] * e->multipliers[1]);
      EXPECT_NEAR(product, std::exp(-2.0 * 0.01 * 2.0 * std::numbers::pi / e->omega), 1e-8);
    }
  }
  EXPECT_NEAR(a[0]->omega, 1.968733484, 1e-8);  // the values measured, for the record
  EXPECT_NEAR(a[1]->omega, 2.023187559, 1e-8);
  // Inside the tongue the period-1 orbit is unstable, outside it is stable.
  for (const ResponsePoint& p : shooting.points) {
    const bool inside = p.omega > a[0]->omega + 1e-6 && p.omega < a[1]->omega - 1e-6;
    const bool outside = p.omega < a[0]->omega - 1e-6 || p.omega > a[1]->omega + 1e-6;
    if (inside) {
      EXPECT_FALSE(p.stable) << p.omega;
    }
    if (outside) {
      EXPECT_TRUE(p.stable) << p.omega;
    }
  }
}

TEST(PeriodDoubling, CvodeSettlesOnAPeriodTwoOrbitInsideTheTongue) {
  // Just inside the tongue, a long CVODE run from near the unstable period-1 orbit ends on an
  // orbit that repeats every two forcing periods and not every one.
  const double sigma = 0.6, zeta = 0.01, omega = 1.99;
  const HertzContact model(zeta);
  const HarmonicLoad load = HertzContact::Load(sigma, omega);
  Shooting period_one(model, HertzContact::Load(sigma, 0.0));
  const HarmonicBalance linear(model, load);
  const Vector c = linear.LinearGuess(Vector::Zero(1), omega);
  Vector x(2);
  x << linear.SeriesValue(c, 0, 0.0), omega * linear.SeriesValue(c, 0, 0.0, 1);
  ASSERT_TRUE(SolveAtFixedLambda(period_one, omega, &x));
  const auto multipliers = period_one.FloquetMultipliers(x, omega);
  ASSERT_LT(multipliers.front().real(), -1.0);  // unstable through -1
  const double period = 2.0 * std::numbers::pi / omega;
  TimeIntegrator integrator(model, load);
  integrator.Reset(0.0, Vector::Constant(1, x[0] + 1e-3), Vector::Constant(1, x[1]));
  std::vector<Vector> strobe;
  for (int k = 1; k <= 3000; ++k) {
    ASSERT_NE(integrator.Advance(k * period), AdvanceStatus::kFailed);
    if (k > 2996) {
      Vector s(2);
      s << integrator.state().q[0], integrator.state().v[0];
      strobe.push_back(s);
    }
  }
  const double two = (strobe[2] - strobe[0]).norm();
  const double one = (strobe[1] - strobe[0]).norm();
  std::printf("period-2 check: |x(k+2) - x(k)| = %.3e, |x(k+1) - x(k)| = %.3e, |x - x1| = %.3e\n",
              two, one, (strobe[0] - x).norm());
  EXPECT_LT(two, 1e-6);
  EXPECT_GT(one, 1e-3);

  // The tongue's upper doubling (2.023188) is supercritical: its period-2 branch, switched
  // onto and continued by shooting over two periods, is stable and passes through the orbit
  // CVODE settled on.
  const FrequencyResponse curve = TongueCurve(PeriodicMethod::kShooting);
  const auto doublings = Doublings(curve);
  ASSERT_EQ(doublings.size(), 2u);
  const FrequencyResponse branch = DoubledBranch(*doublings[1], 1.9);
  ASSERT_TRUE(branch.ok()) << branch.summary.BriefReport();
  ShootingOptions over_two;
  over_two.periods = 2;
  const Shooting period_two(model, HertzContact::Load(sigma, 0.0), over_two);
  double closest = INFINITY;
  for (size_t i = 0; i + 1 < branch.points.size(); ++i) {
    const ResponsePoint& a = branch.points[i];
    const ResponsePoint& b = branch.points[i + 1];
    if ((a.omega - omega) * (b.omega - omega) > 0.0 || a.omega == b.omega) continue;
    const double w = (omega - a.omega) / (b.omega - a.omega);
    Vector guess = (1.0 - w) * a.harmonics + w * b.harmonics;
    if (!SolveAtFixedLambda(period_two, omega, &guess)) continue;
    EXPECT_LT(std::abs(period_two.FloquetMultipliers(guess, omega).front()), 1.0);
    for (const Vector& state : strobe) closest = std::min(closest, (guess - state).norm());
  }
  std::printf("stable period-2 branch vs CVODE's attractor: %.3e\n", closest);
  // CVODE's strobe after 3000 periods (rtol 1e-11) against the shooting orbit.
  EXPECT_LT(closest, 1e-7);
}

TEST(PeriodDoubling, SwitchesOntoThePeriodTwoBranchAtTheDoubling) {
  // Switched onto at the tongue's first period doubling and continued by shooting over two
  // forcing periods. The doubling is subcritical: the period-2 orbits exist on the stable side
  // (omega below it), unstable, which is why the CVODE run above leaves for a distant orbit.
  const double sigma = 0.6, zeta = 0.01;
  const FrequencyResponse curve = TongueCurve(PeriodicMethod::kShooting);
  const auto doublings = Doublings(curve);
  ASSERT_EQ(doublings.size(), 2u);
  const FrequencyResponse branch = DoubledBranch(*doublings[0], 1.85);
  ASSERT_TRUE(branch.ok()) << branch.summary.BriefReport();
  ASSERT_GE(branch.points.size(), 10u);
  const HertzContact model(zeta);
  // An independent check of each orbit: CVODE at rtol 1e-13 from its state, over one and two
  // forcing periods.
  IntegratorOptions tight;
  tight.relative_tolerance = 1e-13;
  tight.absolute_tolerance = 1e-15;
  double worst_two = 0.0, least_one = INFINITY, highest = 0.0;
  for (const ResponsePoint& p : branch.points) {
    highest = std::max(highest, p.omega);
    EXPECT_FALSE(p.stable) << p.omega;
    TimeIntegrator integrator(model, HertzContact::Load(sigma, p.omega), tight);
    integrator.Reset(0.0, p.harmonics.head(1), p.harmonics.tail(1));
    const double period = 2.0 * std::numbers::pi / p.omega;
    ASSERT_NE(integrator.Advance(period), AdvanceStatus::kFailed);
    Vector after_one(2);
    after_one << integrator.state().q[0], integrator.state().v[0];
    ASSERT_NE(integrator.Advance(2.0 * period), AdvanceStatus::kFailed);
    Vector after_two(2);
    after_two << integrator.state().q[0], integrator.state().v[0];
    worst_two = std::max(worst_two, (after_two - p.harmonics).norm());
    least_one = std::min(least_one, (after_one - p.harmonics).norm());
  }
  std::printf("period-2 branch: %zu points, omega up to %.9f (doubling at %.9f), |P^2 x - x| <= %.3e, "
              "|P x - x| >= %.3e\n", branch.points.size(), highest, doublings[0]->omega, worst_two, least_one);
  // Shooting's residual at rtol 1e-11, amplified by (M^2 - I)^-1 near the branch point.
  EXPECT_LT(worst_two, 1e-7);
  // Not the period-1 orbit: far from it except right at the branch point, where the branch
  // is born with zero amplitude (the first step is 1e-2 along the eigenvector).
  EXPECT_GT(least_one, 1e-3);
  // The branch turns at the doubling (omega - omega_pd ~ -amplitude^2): its highest sampled
  // frequency lies just below it.
  EXPECT_LE(highest, doublings[0]->omega + 1e-8);
  EXPECT_GT(highest, doublings[0]->omega - 1e-3);

  // Harmonic balance in harmonics of omega/2 finds the same period-2 orbit: at a branch point
  // in contact throughout, started from the shooting orbit's own Fourier coefficients.
  const ResponsePoint* chosen = nullptr;
  for (const ResponsePoint& p : branch.points) {
    if (p.orbit.eta_min > -1.3 && p.orbit.eta_min < -0.8) chosen = &p;
  }
  ASSERT_NE(chosen, nullptr);
  ShootingOptions over_two;
  over_two.periods = 2;
  const Shooting period_two(model, HertzContact::Load(sigma, 0.0), over_two);
  const PeriodicResponse orbit = period_two.Analyse(chosen->harmonics, chosen->omega);
  HarmonicBalanceOptions hb_options;
  hb_options.subharmonic = 2;
  hb_options.harmonics = 24;
  hb_options.hill_harmonics = 0;
  HarmonicBalance hb(model, HertzContact::Load(sigma, 0.0), hb_options);
  Vector u = Vector::Zero(hb.num_unknowns());
  const size_t count = orbit.q0.size();
  for (size_t j = 0; j < count; ++j) {
    const double phi = 2.0 * std::numbers::pi * static_cast<double>(j) / static_cast<double>(count);
    u[0] += orbit.q0[j] / static_cast<double>(count);
    for (int k = 1; k <= 24; ++k) {
      u[2 * k - 1] += 2.0 * orbit.q0[j] * std::cos(k * phi) / static_cast<double>(count);
      u[2 * k] += 2.0 * orbit.q0[j] * std::sin(k * phi) / static_cast<double>(count);
    }
  }
  ASSERT_TRUE(SolveAtFixedLambda(hb, chosen->omega, &u));
  const OrbitSummary s = hb.Summarize(u, chosen->omega);
  std::printf("HB(omega/2) at omega = %.6f: eta_min %.12f (shooting %.12f), eta_max %.12f (%.12f), "
              "first harmonic %.3e, H = %d\n", chosen->omega, s.eta_min, orbit.q0_min, s.eta_max,
              orbit.q0_max, std::hypot(u[1], u[2]), hb.harmonics());
  // HB at its 1e-9 truncation tolerance on a smooth orbit, shooting at rtol 1e-11.
  EXPECT_NEAR(s.eta_min, orbit.q0_min, 1e-8);
  EXPECT_NEAR(s.eta_max, orbit.q0_max, 1e-8);
  EXPECT_NEAR(s.mean_load, 1.0, 1e-8);           // the exact invariant mean(f) = 1
  EXPECT_GT(std::hypot(u[1], u[2]), 1e-2);       // a harmonic of omega/2: not period 1
}

}  // namespace
}  // namespace hertzcont
