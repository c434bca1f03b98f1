#include "hertzcont/periodic/contact_loss.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/SVD>

#include <cmath>
#include <cstdio>

#include "hertzcont/analytic/exact_backbone.h"
#include "hertzcont/analytic/multiple_scales.h"
#include "hertzcont/continuation/continue.h"
#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/ode/free_vibration.h"
#include "hertzcont/periodic/harmonic_balance.h"
#include "hertzcont/periodic/two_parameter.h"

namespace hertzcont {
namespace {

// Central differences of the augmented residual against its Jacobian, at a point off the curve.
double JacobianError(ContinuationProblem& p, const Vector& z, double sigma) {
  const int n = static_cast<int>(z.size());
  Vector r, jl;
  Matrix j;
  EXPECT_TRUE(p.Evaluate(z, sigma, &r, &j, &jl));
  double worst = 0.0;
  const double h = 1e-6;
  for (int k = 0; k <= n; ++k) {
    Vector rp, rm;
    if (k < n) {
      Vector zp = z, zm = z;
      zp[k] += h;
      zm[k] -= h;
      EXPECT_TRUE(p.Evaluate(zp, sigma, &rp, nullptr, nullptr));
      EXPECT_TRUE(p.Evaluate(zm, sigma, &rm, nullptr, nullptr));
    } else {
      EXPECT_TRUE(p.Evaluate(z, sigma + h, &rp, nullptr, nullptr));
      EXPECT_TRUE(p.Evaluate(z, sigma - h, &rm, nullptr, nullptr));
    }
    const Vector fd = (rp - rm) / (2.0 * h);
    const Vector exact = k < n ? Vector(j.col(k)) : jl;
    worst = std::max(worst, (fd - exact).lpNorm<Eigen::Infinity>() / (1.0 + exact.lpNorm<Eigen::Infinity>()));
  }
  return worst;
}

TEST(TwoParameterSystems, JacobiansMatchFiniteDifferences) {
  const HertzContact model(0.005);
  HarmonicBalanceOptions hb_options;
  hb_options.harmonics = 20;
  hb_options.hill_harmonics = 0;
  HarmonicBalance hb(model, HertzContact::Load(1.0, 0.95), hb_options,
                     HarmonicBalance::Parameter::kForcingScale);
  Shooting shooting(model, HertzContact::Load(1.0, 0.95), {}, Shooting::Parameter::kForcingScale);
  const double sigma = 0.0125;
  Vector u = hb.LinearGuess(Vector::Zero(1), sigma);
  ASSERT_TRUE(SolveAtFixedLambda(hb, sigma, &u));
  Vector x(2);
  x << hb.SeriesValue(u, 0, 0.0), 0.95 * hb.SeriesValue(u, 0, 0.0, 1);
  ASSERT_TRUE(SolveAtFixedLambda(shooting, sigma, &x));
  Vector z_hb(u.size() + 1), z_sh(3);
  z_hb << u, 0.95;
  z_sh << x, 0.95;
  GrazingSystem grazing_hb(hb), grazing_sh(shooting);
  FoldSystem fold_hb(hb, Vector::Ones(u.size()), z_hb, sigma);
  FoldSystem fold_sh(shooting, Vector::Ones(2), z_sh, sigma);
  // Central differences with h = 1e-6 carry ~1e-10 truncation and ~1e-8 noise from the
  // integrator (shooting) and the located minimum (least gap); the fold system's own
  // second-derivative row is a central difference too.
  EXPECT_LT(JacobianError(grazing_hb, z_hb, sigma), 1e-6);
  EXPECT_LT(JacobianError(fold_hb, z_hb, sigma), 1e-6);
  EXPECT_LT(JacobianError(grazing_sh, z_sh, sigma), 1e-6);
  EXPECT_LT(JacobianError(fold_sh, z_sh, sigma), 1e-5);
}

TEST(FoldLocus, PointsAreTheFoldsOfOneParameterCurves) {
  const double zeta = 0.005;
  const FoldLocus locus = HertzFoldLocus(zeta, 0.005, 0.02);
  ASSERT_TRUE(locus.ok()) << locus.summary.BriefReport();
  ASSERT_TRUE(locus.has_cusp);
  // Between cusp and contact loss each sigma has one down and one up fold.
  int checked = 0;
  for (const LocusPoint& p : locus.points) {
    if (p.jump.empty() || p.sigma < 0.007 || p.sigma > 0.0125) continue;
    FrequencyResponseOptions options;
    options.stop_after_two_folds = true;
    options.stability = false;
    const FrequencyResponse curve = HertzFrequencyResponse(p.sigma, zeta, options);
    ASSERT_EQ(curve.folds.size(), 2u) << "sigma = " << p.sigma;
    const ResponseEvent& fold = curve.folds[p.jump == "down" ? 0 : 1];
    EXPECT_EQ(fold.jump, p.jump);
    // Both are harmonic balance at the default truncation tolerance (1e-9), at which a fold
    // sits within 1e-13 of its H = 128 value; the locus' fold is exact for its own H.
    EXPECT_NEAR(fold.omega, p.omega, 1e-9) << "sigma = " << p.sigma << " " << p.jump;
    ++checked;
  }
  EXPECT_GE(checked, 6);
  // Located from either branch, the cusp is the same point.
  EXPECT_LT(locus.cusp_mismatch, 1e-8);
  // The down branch ends where its orbit grazes, just below sigma_star.
  // Harmonic balance follows the down fold to the edge of contact loss, not into it: either
  // the grazing fold orbit is located, or the locus ends within 0.05 of grazing with a note.
  if (locus.grazing.empty()) {
    EXPECT_FALSE(locus.note.empty());
    EXPECT_EQ(locus.points.front().jump, "down");
    EXPECT_LT(locus.points.front().eta_min, -1.45);
  } else {
    EXPECT_NEAR(locus.grazing.front().eta_min, -1.5, 1e-7);
  }
}

TEST(FoldLocus, ByShootingEndsWhereTheDownFoldsOrbitStartsToLoseContact) {
  // The locus stops at contact loss by design (beyond it det(M - I) = 0 also holds at branch
  // points). Shooting's corrector had failed just before that stop, at the corner its period
  // map has there, and the run had exited 3; it now ends there with a note. Independently,
  // harmonic balance locates that fold orbit's grazing (its orbits keep contact up to it):
  // the shooting locus ends within 1e-8 of it in sigma (measured 1.0e-10).
  TwoParameterOptions hb_options;  // from below the cusp, where it locates the grazing
  hb_options.omega_min = 0.6;
  hb_options.omega_max = 1.5;
  const FoldLocus hb = HertzFoldLocus(0.005, 0.005, 0.03, hb_options);
  ASSERT_TRUE(hb.ok()) << hb.summary.BriefReport();
  ASSERT_FALSE(hb.grazing.empty());
  TwoParameterOptions options;
  options.method = PeriodicMethod::kShooting;
  const FoldLocus shooting = HertzFoldLocus(0.005, 0.012, 0.03, options);
  ASSERT_TRUE(shooting.ok()) << shooting.summary.BriefReport();
  EXPECT_NE(shooting.note.find("shooting does not follow the down fold into contact loss"),
            std::string::npos)
      << shooting.note;
  double last_down = 0.0;
  for (const LocusPoint& p : shooting.points) {
    if (p.jump == "down") last_down = std::max(last_down, p.sigma);
  }
  EXPECT_NEAR(last_down, hb.grazing.front().sigma, 1e-8);
}

TEST(FoldLocus, CuspApproachesTheMultipleScalesCuspAtSmallDamping) {
  std::vector<double> sigma_errors, omega_errors;
  for (double zeta : {0.004, 0.002, 0.001}) {
    const double cusp = ForcedMultipleScales::CuspSigma(zeta);
    const FoldLocus locus = HertzFoldLocus(zeta, 0.5 * cusp, 3.0 * cusp);
    ASSERT_TRUE(locus.ok()) << locus.summary.BriefReport();
    ASSERT_TRUE(locus.has_cusp);
    sigma_errors.push_back(std::abs(locus.cusp.sigma / cusp - 1.0));
    omega_errors.push_back(std::abs(locus.cusp.omega - (1.0 - std::sqrt(3.0) * zeta)));
    std::printf("zeta %.4f: cusp sigma %.10f (MS %.10f, rel %.3e), omega %.10f (MS %.10f, %.3e)\n",
                zeta, locus.cusp.sigma, cusp, sigma_errors.back(), locus.cusp.omega,
                1.0 - std::sqrt(3.0) * zeta, omega_errors.back());
  }
  // First-order multiple scales: the cusp's forcing is right to O(zeta) relative, its
  // frequency 1 - sqrt(3) zeta to O(zeta^2). Measured orders 0.98, 0.99 and 1.99, 2.00.
  for (size_t i = 1; i < sigma_errors.size(); ++i) {
    EXPECT_NEAR(std::log2(sigma_errors[i - 1] / sigma_errors[i]), 1.0, 0.1);
    EXPECT_NEAR(std::log2(omega_errors[i - 1] / omega_errors[i]), 2.0, 0.1);
  }
  EXPECT_LT(sigma_errors.back(), 0.01);
}

TEST(FoldLocus, PastTheCuspWithAFoldOutsideTheWindowSaysSo) {
  // The benchmark curve's folds lie at 0.95638 and 0.98339 (AUTO-07p): in omega in [0.97, 1.5]
  // only the upper one. Past the cusp's forcing (multiple scales: 0.00855 at zeta = 0.005)
  // the note had said the window "lies below the cusp's forcing".
  TwoParameterOptions options;
  options.omega_min = 0.97;
  options.omega_max = 1.5;
  const FoldLocus locus = HertzFoldLocus(0.005, 0.012, 0.013, options);
  ASSERT_TRUE(locus.ok()) << locus.summary.BriefReport();
  EXPECT_TRUE(locus.points.empty());
  EXPECT_NE(locus.note.find("past the cusp's forcing"), std::string::npos) << locus.note;
  EXPECT_NE(locus.note.find("one in the window, the other outside it"), std::string::npos)
      << locus.note;
  // Below the cusp the note stays as it was.
  const FoldLocus below = HertzFoldLocus(0.005, 0.004, 0.006);
  ASSERT_TRUE(below.ok()) << below.summary.BriefReport();
  EXPECT_NE(below.note.find("the window lies below the cusp's forcing"), std::string::npos)
      << below.note;
}

TEST(FoldLocus, StartsWithFewerHarmonicsThanTheDefault) {
  // The start's linear guess came from a series of the default 12 harmonics and was copied
  // whole into the locus's own: at 6 it wrote past the end (heap corruption; `jumps
  // --sigma-min 0.005 --sigma-max 0.03 --zeta 0.005 --harmonics 6` aborted). The same
  // locus follows from either start, both adapting H to the same tolerance.
  TwoParameterOptions fewer;
  fewer.harmonic_balance.harmonics = 6;
  const FoldLocus from_six = HertzFoldLocus(0.005, 0.005, 0.03, fewer);
  const FoldLocus from_twelve = HertzFoldLocus(0.005, 0.005, 0.03);
  ASSERT_TRUE(from_six.ok()) << from_six.summary.BriefReport();
  ASSERT_TRUE(from_twelve.ok()) << from_twelve.summary.BriefReport();
  ASSERT_TRUE(from_six.has_cusp);
  ASSERT_TRUE(from_twelve.has_cusp);
  // The cusp is located to the event tolerance on each (1e-9 in arclength).
  EXPECT_NEAR(from_six.cusp.sigma, from_twelve.cusp.sigma, 1e-8);
  EXPECT_NEAR(from_six.cusp.omega, from_twelve.cusp.omega, 1e-8);
}

TEST(FoldLocus, InDampingMeetsTheForcingLocusAtTheSameCusp) {
  // Two different continuations of the same codimension-2 point: the cusp of the locus in
  // sigma at zeta = 0.005 must be the cusp of the locus in zeta at that cusp's sigma.
  const FoldLocus in_sigma = HertzFoldLocus(0.005, 0.004, 0.012);
  ASSERT_TRUE(in_sigma.ok() && in_sigma.has_cusp) << in_sigma.summary.BriefReport();
  const FoldLocus in_zeta = HertzFoldLocusInDamping(in_sigma.cusp.sigma, 0.002, 0.008);
  ASSERT_TRUE(in_zeta.ok()) << "[" << in_zeta.summary.BriefReport() << "] note: " << in_zeta.note;
  ASSERT_TRUE(in_zeta.has_cusp);
  EXPECT_EQ(in_zeta.parameter, "zeta");
  std::printf("cusp in zeta: zeta %.12f omega %.12f (in sigma: %.12f)\n", in_zeta.cusp.zeta,
              in_zeta.cusp.omega, in_sigma.cusp.omega);
  // Both cusps are located to the fold tangent tolerance along their loci; the loci are
  // tangent to each other's parameter there, so the other coordinate moves at second order.
  EXPECT_NEAR(in_zeta.cusp.zeta, 0.005, 1e-8);
  EXPECT_NEAR(in_zeta.cusp.omega, in_sigma.cusp.omega, 1e-8);
  // Points of the locus in zeta are folds of one-parameter curves at their damping (away
  // from contact loss, where HB's folds carry its slow truncation).
  int checked = 0;
  for (const LocusPoint& p : in_zeta.points) {
    if (p.jump.empty() || p.zeta > 0.0045 || p.eta_min < -1.4 || checked >= 4) continue;
    FrequencyResponseOptions options;
    options.stop_after_two_folds = true;
    options.stability = false;
    const FrequencyResponse curve = HertzFrequencyResponse(p.sigma, p.zeta, options);
    ASSERT_EQ(curve.folds.size(), 2u) << "zeta = " << p.zeta;
    EXPECT_NEAR(curve.folds[p.jump == "down" ? 0 : 1].omega, p.omega, 1e-9) << p.zeta;
    ++checked;
  }
  EXPECT_EQ(checked, 4);
  EXPECT_THROW(HertzFoldLocusInDamping(-0.01, 0.002, 0.008), std::invalid_argument);
}

// The re-solves' integrator, a hundred times tighter than the boundaries', and their Newton.
ShootingOptions TightShooting() {
  ShootingOptions tight;
  tight.integrator.relative_tolerance = 1e-13;
  tight.integrator.absolute_tolerance = 1e-15;
  return tight;
}
ContinuationOptions ReSolveNewton() {
  ContinuationOptions newton;
  newton.newton_tolerance = 1e-10;
  return newton;
}

TEST(ContactLossBoundary, EveryPointGrazesByADirectShootingSolve) {
  const double zeta = 0.005;
  std::vector<double> sigma_star, omega_star;
  for (PeriodicMethod method : {PeriodicMethod::kShooting, PeriodicMethod::kHarmonicBalance}) {
    TwoParameterOptions options;
    options.method = method;
    options.omega_min = 0.93;
    options.omega_max = 0.98;
    const ContactLossBoundary b = HertzContactLossBoundary(zeta, options);
    ASSERT_TRUE(b.ok()) << b.summary.BriefReport();
    ASSERT_GE(b.boundary.size(), 10u);
    const HertzContact model(zeta);
    // Two checks by shooting with an integrator a hundred times tighter than the boundary's:
    // (a) a re-solve at fixed (omega, sigma), whose accuracy is its residual noise (~3e-12)
    // over the smallest singular value of monodromy - I; it is ill-posed where the boundary
    // runs along the jump-down fold (just above sigma_star), so only points with that value
    // above 1e-2 are re-solved, to a Newton tolerance of 1e-10; (b) for shooting, the
    // boundary's own orbit integrated over one period: periodic and grazing to 1e-9.
    const ShootingOptions tight = TightShooting();
    const ContinuationOptions newton = ReSolveNewton();
    double worst = 0.0, worst_periodicity = 0.0, worst_own = 0.0;
    int at_fold = 0;
    double worst_at = 0.0;
    for (const LocusPoint& p : b.boundary) {
      const Shooting direct(model, HertzContact::Load(p.sigma, 0.0), tight);
      Vector x = p.state;
      if (method == PeriodicMethod::kHarmonicBalance) {
        HarmonicBalanceOptions h;
        h.harmonics = (static_cast<int>(p.state.size()) - 1) / 2;
        h.min_harmonics = 1;
        h.max_harmonics = std::max(h.harmonics, 128);
        const HarmonicBalance series(model, HertzContact::Load(p.sigma, 0.0), h);
        x.resize(2);
        x << series.SeriesValue(p.state, 0, 0.0), p.omega * series.SeriesValue(p.state, 0, 0.0, 1);
      }
      Vector r;
      Matrix jacobian;
      ASSERT_TRUE(direct.Evaluate(x, p.omega, &r, &jacobian, nullptr));
      const double smallest = Eigen::JacobiSVD<Matrix>(jacobian).singularValues().minCoeff();
      if (method == PeriodicMethod::kShooting) {
        // The boundary's own orbit, integrated a hundred times more tightly.
        worst_periodicity = std::max(worst_periodicity, r.lpNorm<Eigen::Infinity>());
        worst_own = std::max(worst_own, std::abs(direct.Analyse(x, p.omega).q0_min + 1.5));
      }
      if (smallest < 1e-2) {
        ++at_fold;
        continue;
      }
      ASSERT_TRUE(SolveAtFixedLambda(direct, p.omega, &x, newton)) << p.omega << " " << p.sigma;
      const double error = std::abs(direct.Analyse(x, p.omega).q0_min + 1.5);
      if (error > worst) worst_at = p.omega;
      worst = std::max(worst, error);
    }
    std::printf("%s: %zu points (%d near the fold), worst |eta_min + 3/2| %.3e re-solved (at "
                "omega = %.6f), %.3e own, periodicity %.3e\n",
                method == PeriodicMethod::kShooting ? "shooting" : "hb", b.boundary.size(), at_fold,
                worst, worst_at, worst_own, worst_periodicity);
    // Shooting is exact to its integrator; HB's grazing orbits carry its truncation error,
    // algebraic at grazing (measured 3.7e-8 at the rig's grazing points).
    EXPECT_LT(worst, method == PeriodicMethod::kShooting ? 1e-9 : 1e-7);
    EXPECT_LT(worst_periodicity, 1e-9);
    EXPECT_LT(worst_own, 1e-9);
    EXPECT_LT(at_fold, static_cast<int>(b.boundary.size()) / 4);
    sigma_star.push_back(b.sigma_star);
    omega_star.push_back(b.omega_star);
  }
  // HB's grazing orbits are off by its truncation (~3e-9 in eta_min here); the minimum is
  // flat, so sigma_star moves by far less (3e-11 measured) and omega_star by ~1e-8.
  EXPECT_NEAR(sigma_star[0], sigma_star[1], 1e-9);
  EXPECT_NEAR(omega_star[0], omega_star[1], 1e-7);
}

// |eta_min + 3/2| of harmonic balance boundary points re-solved by shooting at their (omega,
// sigma), integrator 1e-13, where monodromy - I is well conditioned (see the test above).
double WorstShootingGrazingError(const ContactLossBoundary& b, double zeta, int* solved) {
  *solved = 0;
  const HertzContact model(zeta);
  const ShootingOptions tight = TightShooting();
  const ContinuationOptions newton = ReSolveNewton();
  double worst = 0.0;
  for (size_t i = 0; i < b.boundary.size(); i += 4) {
    const LocusPoint& p = b.boundary[i];
    HarmonicBalanceOptions h;
    h.harmonics = (static_cast<int>(p.state.size()) - 1) / 2;
    h.min_harmonics = 1;
    h.max_harmonics = std::max(h.harmonics, 128);
    const HarmonicBalance series(model, HertzContact::Load(p.sigma, 0.0), h);
    Vector x(2);
    x << series.SeriesValue(p.state, 0, 0.0), p.omega * series.SeriesValue(p.state, 0, 0.0, 1);
    const Shooting direct(model, HertzContact::Load(p.sigma, 0.0), tight);
    Vector r;
    Matrix jacobian;
    if (!direct.Evaluate(x, p.omega, &r, &jacobian, nullptr)) return INFINITY;
    if (Eigen::JacobiSVD<Matrix>(jacobian).singularValues().minCoeff() < 1e-2) continue;
    if (!SolveAtFixedLambda(direct, p.omega, &x, newton)) return INFINITY;
    worst = std::max(worst, std::abs(direct.Analyse(x, p.omega).q0_min + 1.5));
    ++*solved;
  }
  return worst;
}

TEST(ContactLossBoundary, WindowsAwayFromThePeakAreReachedFromIt) {
  // A window above, below or within a hair of omega_star: the start is searched around the
  // resonance's peak and the boundary traced from there into the window (these had exited 3:
  // no grazing orbit in the window, no minimum in it, or no Newton start at its lower end).
  const double zeta = 0.005;
  const ContactLossBoundary whole = HertzContactLossBoundary(zeta);
  ASSERT_TRUE(whole.ok()) << whole.summary.BriefReport();
  struct Window {
    double lo, hi;
  };
  for (const Window w :
       {Window{1.0, 1.2}, Window{0.8, 0.9}, Window{0.953, 0.96}, Window{1.5, 3.0}}) {
    TwoParameterOptions options;
    options.omega_min = w.lo;
    options.omega_max = w.hi;
    const ContactLossBoundary b = HertzContactLossBoundary(zeta, options);
    ASSERT_TRUE(b.ok()) << w.lo << " " << b.summary.BriefReport();
    // The same minimum, extrapolated alike (each to ~1e-13, its estimate).
    EXPECT_NEAR(b.sigma_star, whole.sigma_star, 1e-11) << w.lo;
    for (const LocusPoint& p : b.boundary) {
      EXPECT_GE(p.omega, w.lo);
      EXPECT_LE(p.omega, w.hi);
    }
    for (const LocusPoint& e : b.extrema) {
      EXPECT_TRUE((e.omega >= w.lo && e.omega <= w.hi) || e.omega == b.omega_star) << e.omega;
    }
    if (w.lo == 1.5) {
      EXPECT_TRUE(b.boundary.empty());  // sigma_c > sigma_max = 1 up there
      continue;
    }
    ASSERT_GE(b.boundary.size(), 8u) << w.lo;
    // Grazing by shooting, to harmonic balance's truncation at grazing (as above).
    int solved = 0;
    const double worst = WorstShootingGrazingError(b, zeta, &solved);
    std::printf("[%g, %g]: %zu points, %d re-solved by shooting, worst |eta_min + 3/2| %.2e\n",
                w.lo, w.hi, b.boundary.size(), solved, worst);
    EXPECT_LT(worst, 1e-7) << w.lo;
    EXPECT_GE(solved, 2) << w.lo;
  }
  // Below sigma_star nothing grazes: no start, and said so.
  TwoParameterOptions low;
  low.sigma_max = 0.5 * whole.sigma_star;
  const ContactLossBoundary none = HertzContactLossBoundary(zeta, low);
  EXPECT_FALSE(none.ok());
  EXPECT_FALSE(none.grazing_found);
  // A sigma_max between sigma_star and its small-damping estimate's search start (heavy
  // damping, where the estimate runs high) is searched itself.
  TwoParameterOptions between;
  between.sigma_max = 0.66;
  const ContactLossBoundary heavy = HertzSigmaStar(0.25, between);
  ASSERT_TRUE(heavy.ok()) << heavy.summary.BriefReport();
  EXPECT_LT(heavy.sigma_star, 0.66);
  EXPECT_GT(1.02 * heavy.small_damping_estimate, 0.66);
}

TEST(SigmaStar, ScalesWithZetaAsTheEnergyBalancePredicts) {
  const GrazingFreeOrbit free_orbit = MeasureGrazingFreeOrbit();
  std::vector<double> errors;
  for (double zeta : {0.016, 0.008, 0.004, 0.002}) {
    const ContactLossBoundary b = HertzSigmaStar(zeta);
    ASSERT_TRUE(b.ok()) << b.summary.BriefReport();
    errors.push_back(std::abs(b.sigma_star / b.small_damping_estimate - 1.0));
    std::printf("zeta %.4f: sigma* %.12f est %.12f rel %.3e omega* %.10f (omega0(3/2) %.10f, %.3e)\n",
                zeta, b.sigma_star, b.small_damping_estimate, errors.back(), b.omega_star,
                free_orbit.omega0, b.omega_star - free_orbit.omega0);
  }
  // The energy balance on the grazing free orbit is the zeta -> 0 limit; its error is
  // O(zeta^2) relative (measured orders 2.000, and 1.3e-4 at zeta = 0.016), as is omega_star's
  // distance from omega0(3/2).
  for (size_t i = 1; i < errors.size(); ++i) {
    EXPECT_NEAR(std::log2(errors[i - 1] / errors[i]), 2.0, 0.05);
  }
  EXPECT_LT(errors.front(), 2e-4);
}

// sigma(H): the grazing orbit at fixed omega by harmonic balance with H harmonics, alias-free.
double GrazingSigmaAt(double zeta, const LocusPoint& start, int harmonics) {
  const HertzContact model(zeta);
  HarmonicBalanceOptions h;
  h.harmonics = harmonics;
  h.adaptive = false;
  h.samples_per_harmonic = 16;
  h.hill_harmonics = 0;
  HarmonicBalance hb(model, HertzContact::Load(1.0, 0.0), h);
  GrazingSystem system(hb);
  const int n = hb.num_unknowns();
  Vector z = Vector::Zero(n + 1);
  const int kept = std::min<int>(n, static_cast<int>(start.state.size()));
  z.head(kept) = start.state.head(kept);
  z[n] = start.omega;
  Vector normal = Vector::Zero(n + 2);
  normal[n] = 1.0;
  double sigma = start.sigma;
  EXPECT_TRUE(SolveOnHyperplane(system, normal, &z, &sigma));
  return sigma;
}

TEST(SigmaStar, GrazingTruncationErrorDecaysLikeHToTheMinusFive) {
  // The rate the extrapolation assumes, measured independently: at grazing the force is C^2
  // with a jump in its third derivative, so harmonics decay like k^-6 and sigma(H) - sigma_star
  // like H^-5. Over H, 1.25 H, 1.25^2 H, ... successive differences shrink by 1.25^5.
  TwoParameterOptions options;
  options.extrapolate_sigma_star = false;
  const ContactLossBoundary b = HertzSigmaStar(0.005, options);
  ASSERT_TRUE(b.ok()) << b.summary.BriefReport();
  const LocusPoint* minimum = nullptr;
  for (const LocusPoint& e : b.extrema) {
    if (e.jump == "minimum") minimum = &e;
  }
  ASSERT_NE(minimum, nullptr);
  std::vector<double> sigma;
  for (int harmonics : {32, 40, 50, 63}) sigma.push_back(GrazingSigmaAt(0.005, *minimum, harmonics));
  for (size_t i = 2; i < sigma.size(); ++i) {
    const double exponent =
        std::log((sigma[i - 1] - sigma[i - 2]) / (sigma[i] - sigma[i - 1])) / std::log(1.25);
    std::printf("sigma(H) differences: exponent %.3f\n", exponent);
    EXPECT_NEAR(exponent, 5.0, 0.3);
  }
}

TEST(SigmaStar, ExtrapolatedHarmonicBalanceAgreesWithShootingTo1e10) {
  // Shooting is exact at grazing up to its integrator and its Newton's noise floor: at rtol
  // 1e-13 and 1e-14 its sigma_star moved by 7e-14, and by up to 5.4e-13 (4e-11 relative)
  // under changes of the linear solver's rounding alone: the reference's uncertainty.
  TwoParameterOptions exact;
  exact.method = PeriodicMethod::kShooting;
  exact.shooting.integrator.relative_tolerance = 1e-13;
  exact.shooting.integrator.absolute_tolerance = 1e-15;
  const ContactLossBoundary reference = HertzSigmaStar(0.005, exact);
  ASSERT_TRUE(reference.ok()) << reference.summary.BriefReport();
  const ContactLossBoundary hb = HertzSigmaStar(0.005);
  ASSERT_TRUE(hb.ok()) << hb.summary.BriefReport();
  TwoParameterOptions plain;
  plain.extrapolate_sigma_star = false;
  const ContactLossBoundary unextrapolated = HertzSigmaStar(0.005, plain);
  const double error = std::abs(hb.sigma_star - reference.sigma_star);
  std::printf("sigma_star: shooting %.15f, HB extrapolated %.15f (estimate %.2e), HB at "
              "truncation %.15f\n",
              reference.sigma_star, hb.sigma_star, hb.sigma_star_error, unextrapolated.sigma_star);
  EXPECT_LT(error / reference.sigma_star, 1e-10);  // the accuracy (measured 4.3e-11)
  EXPECT_LT(error, hb.sigma_star_error + 6e-13);   // the estimate, with the reference's spread
  // Extrapolation gains 30x at the least against a reference that uncertain (measured 30x
  // and 2500x with the reference at either end of its spread).
  EXPECT_GT(std::abs(unextrapolated.sigma_star - reference.sigma_star), 20.0 * error);
  // omega_star comes from the descent at truncation 1e-7 (measured 1.2e-8 off).
  EXPECT_NEAR(hb.omega_star, reference.omega_star, 1e-7);
}

TEST(SigmaStar, ShootingAgreesWithHarmonicBalanceAtLightDamping) {
  // At light damping I - M is nearly singular near resonance and amplifies shooting's
  // residual noise (~1e-11 at rtol 1e-12) into Newton steps of up to ~6e-10: with a 1e-11
  // tolerance the boundary's start failed at zeta = 0.002, 0.003 and 0.008. Measured now:
  // 1e-12 to 2.2e-10 relative from extrapolated harmonic balance, the figure of each zeta
  // moving within that range under changes of the linear solver's rounding (shooting's
  // Newton stops at its noise floor). (At zeta = 0.001 the start sits at the noise
  // floor: with Eigen's LU it failed at rtol 1e-12 and was retried at 1e-13, with the
  // project's small LU it converges at once; RetriesAStartThatStallsOnIntegratorNoise
  // checks the retry itself.)
  for (double zeta : {0.001, 0.002, 0.003, 0.008}) {
    TwoParameterOptions shooting;
    shooting.method = PeriodicMethod::kShooting;
    const ContactLossBoundary s = HertzSigmaStar(zeta, shooting);
    ASSERT_TRUE(s.ok()) << zeta << ": " << s.summary.BriefReport();
    const ContactLossBoundary hb = HertzSigmaStar(zeta);
    ASSERT_TRUE(hb.ok()) << zeta << ": " << hb.summary.BriefReport();
    EXPECT_NEAR(s.sigma_star / hb.sigma_star, 1.0, 1e-9) << zeta;
    std::printf("zeta = %.3f: shooting %.15f, HB %.15f (%s)\n", zeta, s.sigma_star,
                hb.sigma_star, s.summary.message.c_str());
  }
}

TEST(SigmaStar, RetriesAStartThatStallsOnIntegratorNoise) {
  // With the integrator's noise ten to a hundred times the default's, the start at
  // zeta = 0.001 sits on Newton's noise floor: which tolerance stalls there moves with any
  // change of rounding (measured: rtol 1e-10 stalled, converged, then stalled again as the
  // linear solver and the root finder changed). A start that stalls is retried at a tenth
  // of the tolerances, and every result agrees with harmonic balance's to the looser
  // integration's accuracy (measured 3e-9 relative at most; at rtol 1e-9 a start that did
  // not stall converged at the floor, 4.7e-7 off, hence not that tolerance).
  const ContactLossBoundary hb = HertzSigmaStar(0.001);
  ASSERT_TRUE(hb.ok()) << hb.summary.BriefReport();
  int retried = 0;
  for (double rtol : {1e-10, 1e-11}) {
    TwoParameterOptions shooting;
    shooting.method = PeriodicMethod::kShooting;
    shooting.shooting.integrator.relative_tolerance = rtol;
    shooting.shooting.integrator.absolute_tolerance = 1e-2 * rtol;
    const ContactLossBoundary s = HertzSigmaStar(0.001, shooting);
    ASSERT_TRUE(s.ok()) << rtol << ": " << s.summary.BriefReport();
    if (s.summary.message.find("retried at rtol 1") != std::string::npos) ++retried;
    EXPECT_NEAR(s.sigma_star / hb.sigma_star, 1.0, 1e-8) << rtol;
  }
  EXPECT_GE(retried, 1);
}

TEST(SigmaStar, MapIsTheSameOnOneAndTwoThreads) {
  std::vector<double> zetas;
  for (int i = 0; i < 6; ++i) zetas.push_back(0.003 + 0.001 * i);
  const auto one = HertzSigmaStarMap(zetas, {}, 1);
  const auto two = HertzSigmaStarMap(zetas, {}, 2);
  ASSERT_EQ(one.size(), zetas.size());
  ASSERT_EQ(two.size(), zetas.size());
  for (size_t i = 0; i < zetas.size(); ++i) {
    ASSERT_TRUE(one[i].ok()) << one[i].summary.BriefReport();
    EXPECT_EQ(one[i].sigma_star, two[i].sigma_star);
    EXPECT_EQ(one[i].omega_star, two[i].omega_star);
  }
}

}  // namespace
}  // namespace hertzcont
