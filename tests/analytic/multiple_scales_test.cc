#include "hertzcont/analytic/multiple_scales.h"

#include <gtest/gtest.h>

#include "support/fitted_order.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "hertzcont/analytic/exact_backbone.h"
#include "hertzcont/fourier/harmonic_analyzer.h"
#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/ode/time_integrator.h"

namespace hertzcont {
namespace {

using testing_support::FittedOrder;

const std::vector<double> kSmallAlphas{0.0125, 0.025, 0.05, 0.1};

TEST(MultipleScalesFree, BackboneErrorIsThirdOrderWithCoefficientMinusOneOver486) {
  // Eq. 14 is the multiple-scales backbone in the fundamental amplitude a = alpha - alpha^2/18
  // (eq. 13), written in alpha: 1 - a^2/54 = 1 - alpha^2/54 + alpha^3/486 + O(alpha^4). So the
  // first term eq. 14 leaves out is alpha^3/486: the error must be third order, and its
  // coefficient -1/486.
  std::vector<double> errors;
  for (double alpha : kSmallAlphas) {
    errors.push_back(FreeMultipleScales(alpha).omega0 - ExactBackbone(alpha).omega0);
  }
  EXPECT_NEAR(FittedOrder(kSmallAlphas, errors), 3.0, 0.05);
  const double alpha = kSmallAlphas.front();
  // The next term is O(alpha^4): relative to the alpha^3 term it is O(alpha) = 1.25e-2.
  EXPECT_NEAR(errors.front() / std::pow(alpha, 3), -1.0 / 486.0, 0.03 / 486.0);
}

TEST(MultipleScalesFree, MaximumErrorIsFourthOrder) {
  // Eq. 15 is exact through alpha^3, so its error starts at alpha^4.
  std::vector<double> errors;
  for (double alpha : kSmallAlphas) {
    errors.push_back(FreeMultipleScales(alpha).eta_max - ExactBackbone(alpha).eta_max);
  }
  EXPECT_NEAR(FittedOrder(kSmallAlphas, errors), 4.0, 0.05);
}

TEST(MultipleScalesFree, CorrectedEquation13StartsAtMinusAlpha) {
  // With the cos(2 omega tau) term as +(alpha^2/36 - alpha^3/324) the initial condition holds
  // identically; the paper's printed sign would give eta(0) = -alpha - alpha^2/18.
  for (double alpha : {0.1, 0.7, 1.5}) {
    const MultipleScalesFree ms = FreeMultipleScales(alpha);
    EXPECT_NEAR(ms.Eta(0.0), -alpha, 1e-15);
    EXPECT_NEAR(ms.Eta(M_PI / ms.omega0), ms.eta_max, 1e-15);  // eq. 15 is eq. 13 at pi
  }
}

TEST(MultipleScalesFree, HarmonicsOfEquation13MatchTimeIntegrationToFourthOrder) {
  // Independent check: integrate the free motion with CVODE over one exact period, take its
  // harmonics with FFTW, and compare the mean, cos and cos 2 coefficients of eq. 13. They are
  // correct through alpha^3, so the differences must fall off as alpha^4.
  const HertzContact model(0.0);
  const HarmonicLoad load = HertzContact::Load(0.0, 1.0);
  const int n = 64;
  const HarmonicAnalyzer analyzer(n);
  std::vector<double> mean_errors, h1_errors, h2_errors, h3;
  for (double alpha : kSmallAlphas) {
    const double period = ExactBackbone(alpha).period;
    IntegratorOptions options;
    options.relative_tolerance = 1e-13;
    options.absolute_tolerance = 1e-15;
    TimeIntegrator integrator(model, load, options);
    integrator.Reset(0.0, Vector::Constant(1, -alpha), Vector::Zero(1));
    std::vector<double> samples(n);
    for (int j = 0; j < n; ++j) {
      if (j > 0) integrator.Advance(j * period / n);
      samples[static_cast<size_t>(j)] = integrator.state().q[0];
    }
    const Harmonics h = analyzer.Analyze(samples, 3);
    const MultipleScalesFree ms = FreeMultipleScales(alpha);
    mean_errors.push_back(ms.mean - h.mean);
    h1_errors.push_back(ms.h1 - h.cosine[0]);
    h2_errors.push_back(ms.h2 - h.cosine[1]);
    h3.push_back(h.cosine[2]);
    EXPECT_LT(std::abs(h.sine[0]), 1e-11);  // the motion is even about tau = 0
  }
  EXPECT_NEAR(FittedOrder(kSmallAlphas, mean_errors), 4.0, 0.1);
  EXPECT_NEAR(FittedOrder(kSmallAlphas, h1_errors), 4.0, 0.1);
  EXPECT_NEAR(FittedOrder(kSmallAlphas, h2_errors), 4.0, 0.1);
  // "The contribution of the cos 3 term is found to be equal to zero" (to this order).
  EXPECT_LT(std::abs(h3.back()), std::pow(kSmallAlphas.back(), 4));
}

TEST(ForcedMultipleScales, StatesSatisfyTheRelationAndInvertFrequencies) {
  const ForcedMultipleScales ms(0.013, 0.005);
  for (double omega : {0.9, 0.96, 0.975, 0.99, 1.05}) {
    for (const MultipleScalesState& s : ms.StatesAt(omega)) {
      EXPECT_NEAR(ms.Residual(omega, s.amplitude), 0.0, 1e-15);
      const std::vector<double> back = ms.FrequenciesAt(s.amplitude);
      ASSERT_EQ(back.size(), 2u);
      EXPECT_NEAR(std::min(std::abs(back[0] - omega), std::abs(back[1] - omega)), 0.0, 1e-12);
    }
  }
  // The two branches straddle the backbone 1 + kappa a^2 and meet at the peak amplitude
  // sigma / (2 zeta): just below it their half-distance is zeta sqrt(2 delta) for a = peak (1 - delta).
  const double peak = 0.013 / (2 * 0.005);
  for (double a : {0.3, 0.9, peak * (1 - 1e-8)}) {
    const std::vector<double> pair = ms.FrequenciesAt(a);
    ASSERT_EQ(pair.size(), 2u);
    EXPECT_NEAR(0.5 * (pair[0] + pair[1]), 1.0 + kBackboneKappa * a * a, 1e-15);
  }
  const std::vector<double> near_peak = ms.FrequenciesAt(peak * (1 - 1e-8));
  EXPECT_NEAR(0.5 * (near_peak[1] - near_peak[0]) / (0.005 * std::sqrt(2e-8)), 1.0, 1e-6);
  EXPECT_TRUE(ms.FrequenciesAt(peak * (1 + 1e-8)).empty());
}

TEST(ForcedMultipleScales, FoldsBoundTheThreeSolutionWindow) {
  // Independent of the discriminant: the cubic solved directly has three positive roots
  // strictly between the folds and one outside.
  const ForcedMultipleScales ms(0.013, 0.005);
  const std::vector<MultipleScalesFold> folds = ms.Folds();
  ASSERT_EQ(folds.size(), 2u);
  EXPECT_EQ(folds[0].jump, "down");
  EXPECT_EQ(folds[1].jump, "up");
  const double eps = 1e-7;
  EXPECT_EQ(ms.StatesAt(folds[0].omega - eps).size(), 1u);
  EXPECT_EQ(ms.StatesAt(folds[0].omega + eps).size(), 3u);
  EXPECT_EQ(ms.StatesAt(folds[1].omega - eps).size(), 3u);
  EXPECT_EQ(ms.StatesAt(folds[1].omega + eps).size(), 1u);
  for (const MultipleScalesFold& fold : folds) {
    EXPECT_NEAR(ms.Residual(fold.omega, fold.amplitude), 0.0, 1e-15);
    // A double root: the relation is stationary in the amplitude there.
    const double h = 1e-5;
    const double slope =
        (ms.Residual(fold.omega, fold.amplitude + h) - ms.Residual(fold.omega, fold.amplitude - h)) /
        (2 * h);
    EXPECT_NEAR(slope, 0.0, 1e-10);
  }
}

TEST(ForcedMultipleScales, FoldsAreBornAtTheCusp) {
  const double zeta = 0.005;
  const double cusp = ForcedMultipleScales::CuspSigma(zeta);
  EXPECT_TRUE(ForcedMultipleScales(0.999 * cusp, zeta).Folds().empty());
  const std::vector<MultipleScalesFold> folds = ForcedMultipleScales(1.001 * cusp, zeta).Folds();
  ASSERT_EQ(folds.size(), 2u);
  // Near the cusp the folds separate like sqrt(sigma - sigma_cusp): closer than 1e-4 here,
  // around omega = 1 - sqrt(3) zeta at the cusp.
  EXPECT_LT(folds[1].omega - folds[0].omega, 1e-4);
  EXPECT_NEAR(folds[0].omega, 1.0 - std::sqrt(3.0) * zeta, 2e-4);
}

TEST(ForcedMultipleScales, RejectsNonPositiveParameters) {
  EXPECT_THROW(ForcedMultipleScales(0.0, 0.01), std::invalid_argument);
  EXPECT_THROW(ForcedMultipleScales(0.01, -0.01), std::invalid_argument);
  EXPECT_THROW(FreeMultipleScales(2.0), std::invalid_argument);
}

}  // namespace
}  // namespace hertzcont
