#include "hertzcont/periodic/backbone.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace hertzcont {
namespace {

// Both against the exact quadrature (analytic/exact_backbone.h), an independent computation.
TEST(Backbone, ShootingMatchesTheQuadrature) {
  // Gauss-Newton on the period stops at the integrator's resolution (10 rtol = 1e-10
  // relative); measured within 1e-11 in omega0 and 6e-11 in eta_max for every alpha.
  for (double alpha : {0.05, 0.3, 0.9, 1.2, 1.4, 1.5}) {
    const BackbonePoint exact = ExactBackbone(alpha);
    const BackbonePoint shooting = ShootingBackbone(alpha);
    ASSERT_TRUE(shooting.converged) << alpha;
    EXPECT_NEAR(shooting.omega0, exact.omega0, 1e-10) << alpha;
    EXPECT_NEAR(shooting.eta_max, exact.eta_max, 2e-10) << alpha;
  }
}

TEST(Backbone, HarmonicBalanceMatchesTheQuadratureSpectrallyUntilGrazing) {
  // At the default truncation tolerance (1e-9 on the first omitted harmonic): measured 4e-14
  // at alpha = 0.9 and 1e-11 at 1.2-1.4. At alpha = 3/2 the orbit grazes, its harmonics
  // decay algebraically and H climbs to 33: 1.9e-10 in omega0, 3.3e-9 in eta_max.
  for (double alpha : {0.05, 0.3, 0.9, 1.2, 1.4}) {
    const BackbonePoint exact = ExactBackbone(alpha);
    const BackbonePoint hb = HarmonicBalanceBackbone(alpha);
    ASSERT_TRUE(hb.converged) << alpha;
    EXPECT_NEAR(hb.omega0, exact.omega0, 1e-10) << alpha;
    EXPECT_NEAR(hb.eta_max, exact.eta_max, 1e-9) << alpha;
  }
  const BackbonePoint grazing = HarmonicBalanceBackbone(1.5);
  ASSERT_TRUE(grazing.converged);
  EXPECT_NEAR(grazing.omega0, ExactBackbone(1.5).omega0, 1e-9);
  EXPECT_NEAR(grazing.eta_max, ExactBackbone(1.5).eta_max, 1e-8);
  EXPECT_GT(grazing.nodes, HarmonicBalanceBackbone(0.9).nodes);  // more harmonics at grazing
}

TEST(Backbone, RejectsAmplitudesBeyondContactLoss) {
  EXPECT_THROW(ShootingBackbone(1.6), std::invalid_argument);
  EXPECT_THROW(HarmonicBalanceBackbone(0.0), std::invalid_argument);
}

}  // namespace
}  // namespace hertzcont
