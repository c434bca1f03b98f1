#include "hertzcont/analytic/exact_backbone.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "hertzcont/model/hertz_contact.h"

namespace hertzcont {
namespace {

TEST(ExactBackbone, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(ExactBackboneOptions{}.IsValid(&why)) << why;
}

TEST(ExactBackbone, TurningPointsHaveTheSameEnergy) {
  // eq. 8-9: V(eta_max) = V(-alpha) = H0 with eta' = 0 at both turning points.
  for (double alpha : {0.05, 0.4, 1.0, 1.5}) {
    const BackbonePoint p = ExactBackbone(alpha);
    EXPECT_TRUE(p.converged);
    // H ~ 1.5 evaluated in a handful of operations: a few ulps (2.2e-16 each).
    EXPECT_NEAR(HertzContact::Hamiltonian(p.eta_max, 0.0), BackboneEnergy(alpha), 2e-15);
    EXPECT_NEAR(HertzContact::Hamiltonian(-alpha, 0.0), BackboneEnergy(alpha), 2e-15);
    EXPECT_GT(p.eta_max, 0.0);
    EXPECT_LT(p.eta_max, alpha);  // softening and asymmetric: the upper excursion is smaller
  }
}

TEST(ExactBackbone, SmallAmplitudeLimitIsTheLinearisedFrequency) {
  // omega0 -> 1 as alpha -> 0, with omega0 = 1 - alpha^2/54 + O(alpha^3).
  const BackbonePoint p = ExactBackbone(1e-4);
  EXPECT_NEAR(p.omega0, 1.0 - 1e-8 / 54.0, 1e-12);
  EXPECT_NEAR(p.period, 2.0 * M_PI / p.omega0, 1e-15);
}

TEST(ExactBackbone, QuadratureConvergesFastUpToContactLoss) {
  // Tanh-sinh error falls like exp(-c / step): a level that agrees with the previous one to
  // 1e-8 is itself already good to far better, so the loose and the default results agree to
  // 1e-8, with a few hundred nodes at most even at alpha = 3/2 (the branch point).
  for (double alpha : {0.1, 0.9, 1.4999, 1.5}) {
    ExactBackboneOptions loose;
    loose.tolerance = 1e-8;
    const BackbonePoint reference = ExactBackbone(alpha);
    EXPECT_TRUE(reference.converged);
    EXPECT_LE(reference.nodes, 600);
    EXPECT_NEAR(ExactBackbone(alpha, loose).period, reference.period, 1e-8 * reference.period);
  }
}

TEST(ExactBackbone, ReportsAnUnconvergedQuadrature) {
  ExactBackboneOptions starved;
  starved.max_nodes = 20;
  EXPECT_FALSE(ExactBackbone(1.5, starved).converged);
}

TEST(ExactBackbone, FrequencyDecreasesMonotonicallyWithAmplitude) {
  double previous = 1.0;
  for (double alpha = 0.1; alpha <= 1.5; alpha += 0.1) {
    const double omega0 = ExactBackbone(alpha).omega0;
    EXPECT_LT(omega0, previous) << alpha;
    previous = omega0;
  }
}

TEST(ExactBackbone, RejectsAlphaOutsideContact) {
  EXPECT_THROW(ExactBackbone(0.0), std::invalid_argument);
  EXPECT_THROW(ExactBackbone(1.5000001), std::invalid_argument);
  try {
    ExactBackbone(1.6);
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "alpha = 1.6 must lie in (0, 1.5] (contact is lost beyond 1.5)");
  }
}

}  // namespace
}  // namespace hertzcont
