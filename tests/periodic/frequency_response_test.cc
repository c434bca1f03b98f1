#include "hertzcont/periodic/frequency_response.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "hertzcont/analytic/multiple_scales.h"
#include "hertzcont/continuation/continue.h"
#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/ode/steady_state.h"
#include "support/fitted_order.h"

namespace hertzcont {
namespace {

using testing_support::FittedOrder;

// How far a shooting state (eta, eta') at phase zero is from periodic when integrated again
// at a hundred times the curves' tolerance (independent of the integrations that found it):
// the state's change over one period. Infinite when the integration fails.
double PeriodicityDefect(double sigma, double zeta, const Vector& state, double omega) {
  const HertzContact model(zeta);
  ShootingOptions tight;
  tight.integrator.relative_tolerance = 1e-13;
  tight.integrator.absolute_tolerance = 1e-15;
  const Shooting again(model, HertzContact::Load(sigma, 0.0), tight);
  Vector residual;
  if (!again.Evaluate(state, omega, &residual, nullptr, nullptr)) return INFINITY;
  return residual.lpNorm<Eigen::Infinity>();
}

TEST(FrequencyResponseOptions, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(FrequencyResponseOptions{}.IsValid(&why)) << why;
  FrequencyResponseOptions bad;
  bad.omega_max = 0.5;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_EQ(why, "omega_max = 0.5 must be > omega_min");
  FrequencyResponseOptions no_turn;
  no_turn.harmonic_balance_tangent_angle = 0.0;
  EXPECT_FALSE(no_turn.IsValid(&why));
  EXPECT_EQ(why, "harmonic_balance_tangent_angle = 0 must lie in (0, 1.5) rad");
}

TEST(FrequencyResponse, FoldsApproachMultipleScalesAtTheFourthOrder) {
  // Multiple-scales ordering: sigma = eps^3 s, zeta = eps^2 z, omega - 1 = O(eps^2). The
  // first-order relation (docs/theory.md §4) captures the O(eps^2) detuning of the folds, so
  // HB (converged, exact force) must differ from it at O(eps^4): a factor 16 per halving.
  std::vector<double> eps_values{0.5, 0.25, 0.125}, lower_errors, upper_errors;
  for (double eps : eps_values) {
    const double sigma = 0.002 * eps * eps * eps, zeta = 0.001 * eps * eps;
    FrequencyResponseOptions options;
    options.stability = false;
    options.omega_min = 1 - 0.08 * eps * eps;
    options.omega_max = 1 + 0.02 * eps * eps;
    options.continuation.initial_step = 0.01 * eps;
    options.continuation.max_step = 0.05 * eps;
    const FrequencyResponse r = HertzFrequencyResponse(sigma, zeta, options);
    const std::vector<MultipleScalesFold> ms = ForcedMultipleScales(sigma, zeta).Folds();
    ASSERT_EQ(r.folds.size(), 2u) << r.BriefReport();
    ASSERT_EQ(ms.size(), 2u);
    lower_errors.push_back(r.folds[0].omega - ms[0].omega);
    upper_errors.push_back(r.folds[1].omega - ms[1].omega);
  }
  EXPECT_NEAR(FittedOrder(eps_values, lower_errors), 4.0, 0.15);
  EXPECT_NEAR(FittedOrder(eps_values, upper_errors), 4.0, 0.15);
}

TEST(FrequencyResponse, FoldFrequenciesConvergeInH) {
  // Fixed H = 4, 8, 16, 32 (no adaptation): successive differences of both fold frequencies
  // must decrease (geometric convergence of a smooth orbit; the lower fold, near grazing,
  // converges more slowly). The table is in docs/validation.md.
  std::vector<std::vector<double>> folds;
  for (int h : {4, 8, 16, 32}) {
    FrequencyResponseOptions options;
    options.stability = false;
    options.harmonic_balance.harmonics = h;
    options.harmonic_balance.min_harmonics = h;
    options.harmonic_balance.adaptive = false;
    const FrequencyResponse r = HertzFrequencyResponse(0.013, 0.005, options);
    ASSERT_EQ(r.folds.size(), 2u) << "H = " << h;
    folds.push_back({r.folds[0].omega, r.folds[1].omega});
  }
  for (int f = 0; f < 2; ++f) {
    const double d1 = std::abs(folds[0][f] - folds[1][f]);
    const double d2 = std::abs(folds[1][f] - folds[2][f]);
    const double d3 = std::abs(folds[2][f] - folds[3][f]);
    EXPECT_GT(d1, d2) << "fold " << f;
    // Once converged to rounding, differences cannot fall further.
    EXPECT_TRUE(d2 > d3 || d2 < 1e-12) << "fold " << f << ": " << d2 << " " << d3;
  }
}

// Every point of a default-accuracy curve against the same orbit solved again at its omega
// with H = 128 (converged to rounding there, table in docs/validation.md): the largest
// difference in eta_min, eta_max and ft_rms.
double LargestPointError(const FrequencyResponse& r, double sigma, double zeta) {
  const HertzContact model(zeta);
  HarmonicBalanceOptions fine;
  fine.harmonics = 128;
  fine.adaptive = false;
  fine.hill_harmonics = 0;
  const HarmonicBalance reference(model, HertzContact::Load(sigma, 0.0), fine);
  double largest = 0.0;
  for (const ResponsePoint& p : r.points) {
    Vector u = Vector::Zero(reference.num_unknowns());
    u.head(p.harmonics.size()) = p.harmonics;
    if (!SolveAtFixedLambda(reference, p.omega, &u)) return INFINITY;
    const OrbitSummary s = reference.Summarize(u, p.omega);
    largest = std::max({largest, std::abs(p.orbit.eta_min - s.eta_min),
                        std::abs(p.orbit.eta_max - s.eta_max), std::abs(p.orbit.ft_rms - s.ft_rms)});
  }
  return largest;
}

TEST(FrequencyResponse, DefaultAccuracyHoldsAtEveryPoint) {
  // The default truncation tolerance (1e-9) must deliver every point's eta_min, eta_max and
  // ft_rms to 1e-8, the accuracy the benchmark asks for; measured 1.3e-9 on the benchmark
  // curve. A weaker forcing (sigma = 0.008) keeps the resonance at low H, where the
  // truncation estimate is least reliable: with min_harmonics = 4 a point there was 9.1e-9
  // off (estimate 8.7e-10); from H = 6 up, 1.9e-10. Both are held to twice the tolerance.
  FrequencyResponseOptions options;
  options.stability = false;
  const FrequencyResponse r = HertzFrequencyResponse(0.013, 0.005, options);
  EXPECT_LT(LargestPointError(r, 0.013, 0.005), 2e-9);
  FrequencyResponseOptions weak = options;
  weak.omega_min = 0.9;
  weak.omega_max = 1.05;
  EXPECT_LT(LargestPointError(HertzFrequencyResponse(0.008, 0.005, weak), 0.008, 0.005), 2e-9);
  // The folds' states too, against folds located at fixed H = 64 (converged: the same
  // digits to 1e-11 at H = 32).
  ASSERT_EQ(r.folds.size(), 2u);
  FrequencyResponseOptions converged = options;
  converged.harmonic_balance.harmonics = 64;
  converged.harmonic_balance.min_harmonics = 64;
  converged.harmonic_balance.adaptive = false;
  const FrequencyResponse c = HertzFrequencyResponse(0.013, 0.005, converged);
  ASSERT_EQ(c.folds.size(), 2u);
  for (int f = 0; f < 2; ++f) {
    EXPECT_NEAR(r.folds[f].omega, c.folds[f].omega, 1e-9);
    EXPECT_NEAR(r.folds[f].orbit.eta_min, c.folds[f].orbit.eta_min, 1e-8);
    EXPECT_NEAR(r.folds[f].orbit.eta_max, c.folds[f].orbit.eta_max, 1e-8);
    EXPECT_NEAR(r.folds[f].orbit.ft_rms, c.folds[f].orbit.ft_rms, 1e-8);
  }
}

// Both curves have two folds, those of `a` located, agreeing in omega and in eta's extremes.
void ExpectTheSameTwoFolds(const FrequencyResponse& a, const FrequencyResponse& b,
                           double omega_tolerance, double orbit_tolerance) {
  ASSERT_EQ(a.folds.size(), 2u) << a.BriefReport();
  ASSERT_EQ(b.folds.size(), 2u) << b.BriefReport();
  for (int f = 0; f < 2; ++f) {
    EXPECT_TRUE(a.folds[f].located);
    EXPECT_NEAR(a.folds[f].omega, b.folds[f].omega, omega_tolerance);
    EXPECT_NEAR(a.folds[f].orbit.eta_min, b.folds[f].orbit.eta_min, orbit_tolerance);
    EXPECT_NEAR(a.folds[f].orbit.eta_max, b.folds[f].orbit.eta_max, orbit_tolerance);
  }
}

// Only the events wanted (hertzcont jumps): the path traced at a looser truncation tolerance
// (1e-7) and each event refined to the strict one (1e-9) where it is found. The folds must keep
// the accuracy the benchmark asks for (1e-9 in omega, 1e-8 in their states) against folds
// located at a fixed H = 64, as the strict curve does (measured: omega 1.8e-13 and 1.2e-15
// off, the states 1.5e-9 at most), while the path runs at fewer harmonics (measured: 212
// against 259 over the points; between the folds 8 to 11 where the strict curve has 12 to 19).
TEST(FrequencyResponse, ALooserPathKeepsTheFoldsAtTheStrictTolerance) {
  FrequencyResponseOptions options;
  options.stability = false;
  const FrequencyResponse strict = HertzFrequencyResponse(0.013, 0.005, options);
  options.harmonic_balance.path_truncation_tolerance = 1e-7;
  const FrequencyResponse loose = HertzFrequencyResponse(0.013, 0.005, options);
  FrequencyResponseOptions converged = options;
  converged.harmonic_balance.harmonics = 64;
  converged.harmonic_balance.min_harmonics = 64;
  converged.harmonic_balance.adaptive = false;
  const FrequencyResponse c = HertzFrequencyResponse(0.013, 0.005, converged);
  ASSERT_NO_FATAL_FAILURE(ExpectTheSameTwoFolds(loose, c, 1e-9, 1e-8));
  for (int f = 0; f < 2; ++f) {
    EXPECT_NEAR(loose.folds[f].orbit.ft_rms, c.folds[f].orbit.ft_rms, 1e-8);
    EXPECT_LE(loose.folds[f].orbit.truncation_estimate, 1e-9);  // refined there
  }
  const auto harmonics = [](const FrequencyResponse& r) {
    int sum = 0;
    for (const ResponsePoint& p : r.points) sum += p.orbit.harmonics;
    return sum;
  };
  EXPECT_LT(harmonics(loose), 0.9 * harmonics(strict));
  for (const ResponsePoint& p : loose.points) EXPECT_LE(p.orbit.truncation_estimate, 1e-7);
  // Below the strict tolerance it means nothing: refused.
  HarmonicBalanceOptions bad;
  bad.path_truncation_tolerance = 1e-10;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_EQ(why,
            "path_truncation_tolerance = 1e-10 must be 0 or lie in [truncation_tolerance, 1e-2)");
}

TEST(FrequencyResponse, FewerSamplesWhereTheForceAllowsThemKeepTheCurve) {
  // Three samples per harmonic where the force's aliases are negligible (the default) against
  // four everywhere: two discretisations of the same curve. The aliases allowed are a tenth
  // of the truncation tolerance (1e-9) in the force; the orbit moves by that over the
  // dynamic stiffness at fixed omega, which is singular at a fold. The orbits may differ by
  // at most the truncation tolerance itself, the accuracy the discretisation claims.
  // The folds of the two curves; and each point of the lean curve against its orbit solved
  // again at its omega and H with four samples per harmonic (the two curves' points need not
  // lie at the same places along the branch: comparing them by index had measured how far
  // their steps drifted apart, 3e-10 in eta_min with harmonic balance's larger tangent turn).
  // Measured: 4 points with 64 samples instead of 128, the folds 2e-13 apart in omega and
  // 8e-12 in eta_min; those points at most 1.6e-10 from their orbits with 128 (in eta_min,
  // at omega = 0.9609, 0.0045 above the lower fold; 1e-11 or less at the other three).
  FrequencyResponseOptions options;
  options.stability = false;
  const FrequencyResponse lean = HertzFrequencyResponse(0.013, 0.005, options);
  options.harmonic_balance.lean_samples_per_harmonic = 0;
  const FrequencyResponse four = HertzFrequencyResponse(0.013, 0.005, options);
  ASSERT_NO_FATAL_FAILURE(ExpectTheSameTwoFolds(lean, four, 1e-11, 1e-10));
  EXPECT_NEAR(lean.folds[0].orbit.ft_rms, four.folds[0].orbit.ft_rms, 1e-10);
  EXPECT_NEAR(lean.folds[1].orbit.ft_rms, four.folds[1].orbit.ft_rms, 1e-10);
  const HertzContact model(0.005);
  int fewer = 0;
  double worst = 0.0;
  for (const ResponsePoint& p : lean.points) {
    const OrbitSummary& a = p.orbit;
    EXPECT_GE(a.samples, 3 * a.harmonics);
    if (a.samples >= 4 * a.harmonics) continue;
    ++fewer;
    HarmonicBalanceOptions at_four;
    at_four.harmonics = a.harmonics;
    at_four.adaptive = false;
    at_four.hill_harmonics = 0;
    const HarmonicBalance again(model, HertzContact::Load(0.013, 0.0), at_four);
    ASSERT_GE(again.num_samples(), 4 * a.harmonics);
    Vector u = p.harmonics;
    ASSERT_TRUE(SolveAtFixedLambda(again, p.omega, &u));
    const OrbitSummary b = again.Summarize(u, p.omega);
    worst = std::max({worst, std::abs(a.eta_min - b.eta_min), std::abs(a.eta_max - b.eta_max),
                      std::abs(a.ft_rms - b.ft_rms)});
  }
  EXPECT_LT(worst, options.harmonic_balance.truncation_tolerance);
  EXPECT_GE(fewer, 4);
  EXPECT_EQ(four.points[0].orbit.samples, 32);
}

TEST(FrequencyResponse, ChordStepsLocateTheSameFoldsAsNewton) {
  // The benchmark curve with the default chord corrector and with Newton's factorisation at
  // every iteration: both locate each fold where its tangent's omega component vanishes, to
  // fold_tangent_tolerance (1e-12), so their omegas must agree far below the 1e-9 the
  // benchmark asks for (measured: 1e-14). The fold's state is pinned only to that tolerance
  // over omega'' along the branch (~1e-9; measured 0.3e-9..2.9e-9 apart), so it is held to
  // the benchmark's 1e-8. Measured: 78 factorisations against Newton's 155.
  FrequencyResponseOptions options;
  options.stability = false;
  const FrequencyResponse chord = HertzFrequencyResponse(0.013, 0.005, options);
  options.continuation.chord_contraction = 0.0;
  const FrequencyResponse newton = HertzFrequencyResponse(0.013, 0.005, options);
  ASSERT_NO_FATAL_FAILURE(ExpectTheSameTwoFolds(chord, newton, 1e-12, 1e-8));
  EXPECT_LT(chord.summary.factorisations, 0.6 * newton.summary.factorisations)
      << chord.BriefReport() << "\n" << newton.BriefReport();
}

TEST(FrequencyResponse, DecoupledFactorisationsTraceTheSameImpactingCurve) {
  // The paper's rig down its resonant branch into contact loss (H = 128 beyond the grazing
  // point) with every harmonic coupled in the factorisations, and with the default (those
  // above 12 reduced to their own 2 x 2 blocks). Only the Newton and tangent iterations
  // differ: the residuals are the same discretisation's, so the grazing orbit is the same
  // root, located to event_tolerance (1e-10) in either run, and the landing on omega_min the
  // same orbit, to the corrector's tolerance (1e-9). Measured: 3e-14 and 2e-13 apart (H = 100
  // at the landing), with 120 evaluations against 118 and a third of the time.
  FrequencyResponseOptions options;
  options.stability = false;
  options.from_above = true;  // the resonant branch, which loses contact below omega = 0.957
  options.omega_min = 0.94;
  options.omega_max = 1.1;
  const double sigma = 0.018 * std::sqrt(2.0), zeta = 0.008633336003;
  const FrequencyResponse decoupled = HertzFrequencyResponse(sigma, zeta, options);
  options.harmonic_balance.coupled_harmonics = 0;
  const FrequencyResponse coupled = HertzFrequencyResponse(sigma, zeta, options);
  ASSERT_TRUE(decoupled.ok()) << decoupled.BriefReport();
  ASSERT_TRUE(coupled.ok()) << coupled.BriefReport();
  ASSERT_EQ(decoupled.grazing.size(), 1u) << decoupled.BriefReport();
  ASSERT_EQ(coupled.grazing.size(), 1u) << coupled.BriefReport();
  EXPECT_NEAR(decoupled.grazing[0].omega, coupled.grazing[0].omega, 2e-10);
  const ResponsePoint& a = decoupled.points.back();
  const ResponsePoint& b = coupled.points.back();
  EXPECT_EQ(a.omega, options.omega_min);
  EXPECT_EQ(b.omega, options.omega_min);
  EXPECT_GT(a.orbit.harmonics, 3 * 12);  // decoupled for real
  EXPECT_EQ(a.orbit.harmonics, b.orbit.harmonics);
  EXPECT_NEAR(a.orbit.eta_min, b.orbit.eta_min, 1e-9);
  EXPECT_NEAR(a.orbit.eta_max, b.orbit.eta_max, 1e-9);
  EXPECT_NEAR(a.orbit.ft_rms, b.orbit.ft_rms, 1e-9);
}

TEST(FrequencyResponse, SharedFftPlansGiveTheSameCurve) {
  // Plans from a cache only execute elsewhere: every point the same, bit for bit, and the
  // second curve plans nothing new.
  FrequencyResponseOptions options;
  options.omega_min = 0.85;
  options.omega_max = 1.1;
  const FrequencyResponse own = HertzFrequencyResponse(0.013, 0.005, options);
  options.harmonic_balance.fft_plans = std::make_shared<FftPlans>();
  const FrequencyResponse first = HertzFrequencyResponse(0.013, 0.005, options);
  const int planned = options.harmonic_balance.fft_plans->sizes();
  const FrequencyResponse second = HertzFrequencyResponse(0.013, 0.005, options);
  EXPECT_EQ(options.harmonic_balance.fft_plans->sizes(), planned);
  EXPECT_GE(planned, 2);  // the curve changes H through two sample counts at least
  for (const FrequencyResponse* r : {&first, &second}) {
    ASSERT_EQ(r->points.size(), own.points.size());
    for (size_t i = 0; i < own.points.size(); ++i) {
      EXPECT_EQ(r->points[i].omega, own.points[i].omega) << i;
      EXPECT_EQ(r->points[i].orbit.eta_min, own.points[i].orbit.eta_min) << i;
      EXPECT_EQ(r->points[i].stable, own.points[i].stable) << i;
    }
    ASSERT_EQ(r->folds.size(), 2u);
    EXPECT_EQ(r->folds[0].omega, own.folds[0].omega);
    EXPECT_EQ(r->folds[1].omega, own.folds[1].omega);
  }
}

TEST(FrequencyResponse, JumpLabelsStabilityAndInvariantAlongTheBenchmarkCurve) {
  const FrequencyResponse r = HertzFrequencyResponse(0.013, 0.005, FrequencyResponseOptions{});
  ASSERT_TRUE(r.ok()) << r.BriefReport();
  ASSERT_EQ(r.folds.size(), 2u);
  // Softening: the lower fold ends the resonant branch (a decreasing scan jumps down there).
  EXPECT_EQ(r.folds[0].jump, "down");
  EXPECT_EQ(r.folds[1].jump, "up");
  EXPECT_GT(r.folds[0].orbit.amp_h1, r.folds[1].orbit.amp_h1);
  EXPECT_TRUE(r.grazing.empty());
  // Stability: unstable exactly on the middle branch, between the two folds along the branch.
  std::vector<int> fold_after;
  for (const ResponseEvent& e : r.events) {
    if (e.type == "fold") fold_after.push_back(e.after_point);
  }
  ASSERT_EQ(fold_after.size(), 2u);
  int unstable = 0;
  for (size_t i = 0; i < r.points.size(); ++i) {
    const ResponsePoint& p = r.points[i];
    const int index = static_cast<int>(i);
    const bool middle = index > fold_after[0] && index <= fold_after[1];
    EXPECT_EQ(p.stable, !middle) << "point " << i << ", omega = " << p.omega;
    unstable += !p.stable;
    EXPECT_NEAR(p.orbit.mean_load, 1.0, 1e-10);  // mean(f) = 1 on every periodic orbit
    // Liouville in contact: the exponents sum to -2 zeta (Hill's method keeps it to rounding).
    ASSERT_EQ(p.exponents.size(), 2u);
    EXPECT_NEAR((p.exponents[0] + p.exponents[1]).real(), -2 * 0.005, 1e-9);
  }
  EXPECT_GT(unstable, 0);
}

TEST(FrequencyResponse, ALoneFoldIsLabelledFromItsNeighboursStability) {
  // From omega = 0.97 the benchmark curve has only its upper fold in the window: the branch
  // turns there and leaves at 0.97 on the middle branch. Labelled by its neighbours (stable
  // side the smaller: up), as the whole curve's two-fold rule labels that fold.
  FrequencyResponseOptions options;
  options.omega_min = 0.97;
  const FrequencyResponse r = HertzFrequencyResponse(0.013, 0.005, options);
  ASSERT_TRUE(r.ok()) << r.BriefReport();
  ASSERT_EQ(r.folds.size(), 1u);
  EXPECT_NEAR(r.folds[0].omega, 0.983393310361, 1e-9);
  EXPECT_EQ(r.folds[0].jump, "up");
  // Without stability no side is known to be stable: unknown.
  options.stability = false;
  const FrequencyResponse bare = HertzFrequencyResponse(0.013, 0.005, options);
  ASSERT_EQ(bare.folds.size(), 1u);
  EXPECT_EQ(bare.folds[0].jump, "unknown");
}

TEST(FrequencyResponse, ReportsGrazingWhenTheResonanceLosesContact) {
  // sigma = 0.02 drives the resonant orbit past zero compression near omega = 0.947; a short
  // window keeps the costly impacting part (slow HB convergence) out of the test.
  FrequencyResponseOptions options;
  options.stability = false;
  options.omega_min = 0.9;
  options.omega_max = 1.0;
  options.continuation.max_points = 400;
  options.harmonic_balance.max_harmonics = 48;
  const FrequencyResponse r = HertzFrequencyResponse(0.02, 0.005, options);
  ASSERT_FALSE(r.grazing.empty()) << r.BriefReport();
  const ResponseEvent& g = r.grazing.front();
  EXPECT_TRUE(g.located);
  // Located on the series: eta_min = -3/2 to the bracket's accuracy.
  EXPECT_NEAR(g.orbit.eta_min, -1.5, 1e-8);
  // The side of contact loss: on a softening resonance the amplitude grows along both of its
  // branches toward the jump-down fold, at the lower omega, so every grazing orbit loses
  // contact below itself; the point on that side of it has eta_min below -3/2, the other not.
  for (const ResponseEvent& e : r.grazing) {
    EXPECT_EQ(e.contact_loss, "below") << e.omega;
    const ResponsePoint& p = r.points[static_cast<size_t>(e.after_point)];
    const ResponsePoint& q = r.points[static_cast<size_t>(e.after_point) + 1];
    const ResponsePoint& lower = p.omega < q.omega ? p : q;
    const ResponsePoint& upper = p.omega < q.omega ? q : p;
    EXPECT_LT(lower.orbit.eta_min, -1.5);
    EXPECT_GT(upper.orbit.eta_min, -1.5);
  }
}

// As `hertzcont jumps` runs: down from omega = 1.5 until two folds are found.
FrequencyResponseOptions JumpsOptions() {
  FrequencyResponseOptions options;
  options.stability = false;
  options.stop_after_two_folds = true;
  options.from_above = true;
  options.omega_min = 0.2;
  options.omega_max = 1.5;
  return options;
}

TEST(FrequencyResponse, FromAboveMeetsTheSameTwoFoldsFirst) {
  // Traced down from omega_max, the first two folds are the same as traced up (AUTO-07p's
  // values, data/reference/public_checks.json), although the branch runs the other way.
  FrequencyResponseOptions options = JumpsOptions();
  const FrequencyResponse r = HertzFrequencyResponse(0.013, 0.005, options);
  ASSERT_TRUE(r.ok()) << r.summary.BriefReport();
  ASSERT_EQ(r.folds.size(), 2u);
  EXPECT_NEAR(r.folds[0].omega, 0.956378235770, 1e-11);
  EXPECT_NEAR(r.folds[1].omega, 0.983393310361, 1e-11);
  EXPECT_EQ(r.folds[0].jump, "down");
  EXPECT_GT(r.points.front().omega, r.points.back().omega);
}

TEST(FrequencyResponse, FromAboveDoesNotStepOverANarrowResonance) {
  // Coming down from omega = 1.5, steps of up to 0.6 in omega had passed over the whole
  // resonance at light damping, both ends on the small-amplitude branch: jumps reported "no
  // folds" at zeta = 0.002 (sigma 0.002-0.005) and zeta = 0.005, sigma = 0.0072 and 0.008.
  // With the steps' change of omega capped at 5 zeta the folds are those of a run up through
  // a window around the resonance.
  struct Case {
    double sigma, zeta, omega_min, omega_max;
  };
  for (const Case c : {Case{0.008, 0.005, 0.95, 1.02}, Case{0.003, 0.002, 0.97, 1.01}}) {
    const FrequencyResponse down = HertzFrequencyResponse(c.sigma, c.zeta, JumpsOptions());
    FrequencyResponseOptions window;
    window.stability = false;
    window.omega_min = c.omega_min;
    window.omega_max = c.omega_max;
    const FrequencyResponse up = HertzFrequencyResponse(c.sigma, c.zeta, window);
    ASSERT_EQ(up.folds.size(), 2u) << up.BriefReport();
    ASSERT_EQ(down.folds.size(), 2u) << "sigma = " << c.sigma << ", zeta = " << c.zeta << ": "
                                      << down.BriefReport();
    for (int f = 0; f < 2; ++f) EXPECT_NEAR(down.folds[f].omega, up.folds[f].omega, 1e-9);
  }
}

TEST(FrequencyResponse, HarmonicBalanceDeepInContactLossStallsInsteadOfCreeping) {
  // jumps' run at sigma = 0.018 by harmonic balance: past grazing the corrector fails at
  // every step longer than ~1e-3, and the step used to halve to min_step and double back over
  // a dozen points, again and again: 3583 points and 21 s before "step too small". The stall
  // guard ends it within a few of its windows (measured: 67 points, 0.23 s with Newton's
  // corrector; 234 points, 0.56 s with chord steps, whose cheaper failures let the creep
  // advance a little further per window), with the same verdict that harmonic balance
  // cannot follow this branch. Traced through FrequencyResponseOf (no cap on the steps'
  // change of omega), as for any model. All with the switched damping force sampled
  // (clamped_contact_damping = false): with the clamped damping, the default, harmonic balance
  // follows the branch to both folds (below).
  FrequencyResponseOptions options = JumpsOptions();
  options.harmonic_balance.clamped_contact_damping = false;
  const HertzContact model(0.005);
  const FrequencyResponse r = FrequencyResponseOf(model, HertzContact::Load(0.018, 0.0),
                                                  Vector::Zero(1), options);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.summary.termination, ContinuationTermination::kStalled) << r.BriefReport();
  EXPECT_LT(r.points.size(), 400u);
  ASSERT_FALSE(r.points.empty());
  EXPECT_TRUE(r.points.back().contact_loss);
  // HertzFrequencyResponse caps that change at 5 zeta: the steps never grow far enough to
  // creep, and the run ends at min_step instead (measured: 62 points, 0.23 s), with the
  // same verdict.
  const FrequencyResponse capped = HertzFrequencyResponse(0.018, 0.005, options);
  EXPECT_FALSE(capped.ok());
  EXPECT_LT(capped.points.size(), 400u) << capped.BriefReport();
  ASSERT_FALSE(capped.points.empty());
  EXPECT_TRUE(capped.points.back().contact_loss);
  // With the clamped damping the same search reaches both folds: the jump down deep in
  // contact loss (eta_min = -4.64, in flight for half the period) 2.2e-4 from shooting's
  // (measured; H is capped at 128, and the truncation converges only algebraically there:
  // bound 5e-4), the jump up in contact to the event tolerance.
  FrequencyResponseOptions clamped = JumpsOptions();
  const FrequencyResponse both = HertzFrequencyResponse(0.018, 0.005, clamped);
  ASSERT_TRUE(both.ok()) << both.BriefReport();
  ASSERT_EQ(both.folds.size(), 2u);
  clamped.method = PeriodicMethod::kShooting;
  const FrequencyResponse exact = HertzFrequencyResponse(0.018, 0.005, clamped);
  ASSERT_EQ(exact.folds.size(), 2u) << exact.BriefReport();
  for (int f = 0; f < 2; ++f) {
    std::printf("fold %d: harmonic balance %.9f (eta_min %.4f), shooting %.9f\n", f,
                both.folds[f].omega, both.folds[f].orbit.eta_min, exact.folds[f].omega);
    const bool in_contact = both.folds[f].orbit.eta_min > -1.5;
    EXPECT_NEAR(both.folds[f].omega, exact.folds[f].omega, in_contact ? 1e-9 : 5e-4) << f;
  }
  // The guard is off with stall_points = 0 (not run here: that is the 21 s creep).
  options.continuation.stall_points = -1;
  std::string why;
  EXPECT_FALSE(options.continuation.IsValid(&why));
  EXPECT_NE(why.find("stall_points"), std::string::npos);
}

TEST(FrequencyResponse, ACurveThatTurnsBackToItsStartSaysSo) {
  // Far past the cusp (sigma = 0.3): the branch from omega = 0.6 folds at 0.836 and leaves
  // the window at 0.6 again; the branch from 2.5 runs through to 0.6.
  FrequencyResponseOptions options;
  options.omega_min = 0.6;
  options.omega_max = 2.5;
  options.stability = false;
  const FrequencyResponse up = HertzFrequencyResponse(0.3, 0.0086, options);
  ASSERT_TRUE(up.ok()) << up.BriefReport();
  EXPECT_TRUE(ReturnsToItsStart(up, options));
  options.from_above = true;
  const FrequencyResponse down = HertzFrequencyResponse(0.3, 0.0086, options);
  ASSERT_TRUE(down.ok()) << down.BriefReport();
  EXPECT_FALSE(ReturnsToItsStart(down, options));
  EXPECT_EQ(down.points.back().omega, 0.6);
  // At sigma = 0.4 on [0.5, 1.5] the branch from 0.5 comes back to within a step of it and
  // leaves there (its landing on the bound failed): that is a return too.
  options.from_above = false;
  options.omega_min = 0.5;
  options.omega_max = 1.5;
  const FrequencyResponse back = HertzFrequencyResponse(0.4, 0.0086, options);
  ASSERT_TRUE(back.ok()) << back.BriefReport();
  EXPECT_TRUE(ReturnsToItsStart(back, options)) << back.points.back().omega;
  // The benchmark curve runs from 0.85 through to 1.1.
  FrequencyResponseOptions benchmark;
  benchmark.stability = false;
  EXPECT_FALSE(ReturnsToItsStart(HertzFrequencyResponse(0.013, 0.005, benchmark), benchmark));
}

TEST(FrequencyResponse, TangentsKeepTheDirectionOfTravel) {
  // sigma = 0.4, zeta = 0.02 from omega = 1.2 down by harmonic balance, into orbits that fly
  // (eta_min = -6.35 at 0.7022, 128 harmonics), where the corrector fails at longer steps.
  // A tangent from a held factorisation came oriented along that factorisation's own border,
  // an earlier point's, and at the minimum step (no angle check) it came out reversed: each
  // step went back over the last, between two orbits 1e-8 apart, to max_points (5000 points,
  // 50 s). Oriented along the direction of travel, the branch steps on past 0.7 (only the
  // landing on the bound fails, in the switched force's non-smooth Newton steps).
  FrequencyResponseOptions options;
  options.omega_min = 0.7;
  options.omega_max = 1.2;
  options.from_above = true;
  options.stability = false;
  options.continuation.max_points = 400;
  options.continuation.max_step = 0.1;  // frf's default
  options.harmonic_balance.max_harmonics = 128;
  options.refine_folds_by_shooting = true;
  const FrequencyResponse r = HertzFrequencyResponse(0.4, 0.02, options);
  EXPECT_EQ(r.summary.termination, ContinuationTermination::kReachedBoundary) << r.BriefReport();
  EXPECT_LT(r.summary.rejected_steps, 10) << r.BriefReport();
  ASSERT_GT(r.points.size(), 20u);
  EXPECT_LT(r.points.size(), 100u);
  // Within the last step (0.005 here) of the bound.
  EXPECT_LT(r.points.back().omega, 0.705);
  // The branch has no fold: shooting, exact in contact loss, traces it from 1.2 to 0.7 with
  // none. Every step goes down in omega.
  options.method = PeriodicMethod::kShooting;
  const FrequencyResponse exact = HertzFrequencyResponse(0.4, 0.02, options);
  ASSERT_TRUE(exact.ok()) << exact.BriefReport();
  EXPECT_EQ(exact.points.back().omega, 0.7);
  EXPECT_TRUE(exact.folds.empty());
  EXPECT_TRUE(r.folds.empty());
  for (size_t i = 1; i < r.points.size(); ++i) {
    EXPECT_LT(r.points[i].omega, r.points[i - 1].omega) << i;
  }
}

TEST(FrequencyResponse, AStartTheLinearGuessMissesIsReachedByRaisingTheForcing) {
  // sigma = 0.02, zeta = 0.005 from omega = 0.98, just above the jump-up fold (0.977): the
  // linear response (amplitude 0.5 against the orbit's 1.13) is too far from the one orbit
  // there for Newton, and both methods had exited 3 ("initial point did not converge").
  const double sigma = 0.02, zeta = 0.005, omega = 0.98;
  FrequencyResponseOptions options;
  options.omega_min = omega;
  options.omega_max = 1.2;
  // Independent of both: CVODE integrated from rest at omega until the stroboscopic state
  // stops moving (to 1e-9), onto the orbit the sweep would reach (the only one there, and
  // stable). The bound for harmonic balance against time integration is 1e-7.
  const HertzContact model(zeta);
  const PeriodicResponse settled =
      FindSteadyState(model, HertzContact::Load(sigma, omega), Vector::Zero(1), Vector::Zero(1));
  ASSERT_TRUE(settled.summary.converged()) << settled.summary.BriefReport();
  for (const PeriodicMethod method :
       {PeriodicMethod::kHarmonicBalance, PeriodicMethod::kShooting}) {
    options.method = method;
    const FrequencyResponse r = HertzFrequencyResponse(sigma, zeta, options);
    ASSERT_TRUE(r.ok()) << r.summary.BriefReport();
    EXPECT_TRUE(r.started_by_forcing_ramp);
    ASSERT_FALSE(r.points.empty());
    const ResponsePoint& start = r.points.front();
    EXPECT_EQ(start.omega, omega);
    EXPECT_NEAR(start.orbit.eta_min, settled.q0_min, 1e-7);
    EXPECT_NEAR(start.orbit.eta_max, settled.q0_max, 1e-7);
    EXPECT_NEAR(start.orbit.ft_rms, settled.force_harmonics.rms_fluctuation, 1e-7);
    EXPECT_EQ(r.points.back().omega, options.omega_max);
  }
  // A start the linear response reaches keeps it.
  options.method = PeriodicMethod::kHarmonicBalance;
  options.omega_min = 0.85;
  EXPECT_FALSE(HertzFrequencyResponse(sigma, zeta, options).started_by_forcing_ramp);
}

TEST(FrequencyResponse, AStartInContactLossIsReachedByRaisingTheForcingByShooting) {
  // sigma = 0.5, zeta = 0.05 from omega = 0.8: the orbit there flies (eta_min = -4.6);
  // shooting's Newton from the linear response fails, and so does harmonic balance's ramp of
  // the forcing with the switched damping force sampled (clamped_contact_damping = false);
  // shooting's own ramp reaches it. Harmonic balance's ramp with the clamped damping reaches it
  // too, the same orbit (eta_min measured 1.6e-6 from shooting's, at H = 128, the cap: 1e-5).
  const double sigma = 0.5, zeta = 0.05, omega = 0.8;
  FrequencyResponseOptions options;
  options.method = PeriodicMethod::kShooting;
  options.omega_min = omega;
  options.omega_max = 0.85;
  options.stability = false;
  const FrequencyResponse r = HertzFrequencyResponse(sigma, zeta, options);
  ASSERT_TRUE(r.ok()) << r.summary.BriefReport();
  EXPECT_TRUE(r.started_by_forcing_ramp);
  ASSERT_FALSE(r.points.empty());
  EXPECT_EQ(r.points.front().omega, omega);
  EXPECT_TRUE(r.points.front().contact_loss);
  EXPECT_LT(PeriodicityDefect(sigma, zeta, r.points.front().harmonics, omega), 1e-8);
  // Without a ramp that reaches it, the failure says so.
  options.method = PeriodicMethod::kHarmonicBalance;
  options.harmonic_balance.clamped_contact_damping = false;
  const FrequencyResponse hb = HertzFrequencyResponse(sigma, zeta, options);
  EXPECT_EQ(hb.summary.termination, ContinuationTermination::kInitialPointFailed);
  EXPECT_NE(hb.summary.message.find("raising the forcing"), std::string::npos)
      << hb.summary.message;
  options.harmonic_balance.clamped_contact_damping = true;
  const FrequencyResponse clamped = HertzFrequencyResponse(sigma, zeta, options);
  ASSERT_TRUE(clamped.ok()) << clamped.BriefReport();
  EXPECT_TRUE(clamped.started_by_forcing_ramp);
  ASSERT_FALSE(clamped.points.empty());
  EXPECT_EQ(clamped.points.front().omega, omega);
  std::printf("the start's eta_min: shooting %.10f, harmonic balance %.10f\n",
              r.points.front().orbit.eta_min, clamped.points.front().orbit.eta_min);
  EXPECT_NEAR(clamped.points.front().orbit.eta_min, r.points.front().orbit.eta_min, 1e-5);
}

TEST(SteadyStatesAt, AnOmegaTheBranchFromBelowNeverReachesIsFoundFromAbove) {
  // sigma = 0.3, zeta = 0.0086: the branch traced up from omega = 0.6 impacts, folds at
  // 0.836 and runs back out of the window; omega = 2 lies on the branch from above (it had
  // returned no orbit, and `floquet` exited 3 saying "0 of the orbits did not converge").
  const double sigma = 0.3, zeta = 0.008633336003, omega = 2.0;
  FrequencyResponseOptions options;
  options.omega_min = 0.6;
  options.omega_max = 2.5;
  int failures = -1;
  const std::vector<ResponsePoint> orbits =
      HertzSteadyStatesAt(sigma, zeta, omega, options, &failures);
  EXPECT_EQ(failures, 0);
  ASSERT_EQ(orbits.size(), 1u);
  EXPECT_LT(PeriodicityDefect(sigma, zeta, orbits[0].harmonics, omega), 1e-8);
  // Far above resonance the response is the linear one to O(sigma^2): amplitude about
  // sigma / |1 - omega^2| = 0.1 (0.0995 measured), and it keeps contact.
  EXPECT_NEAR(0.5 * (orbits[0].orbit.eta_max - orbits[0].orbit.eta_min), sigma / 3.0, 0.01);
  EXPECT_FALSE(orbits[0].contact_loss);
}

}  // namespace
}  // namespace hertzcont
