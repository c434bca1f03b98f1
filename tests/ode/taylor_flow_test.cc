// The Taylor-series variational flow against CVODE's (an independent integrator), against
// finite differences of itself, and on a conserved quantity.
#include "hertzcont/ode/taylor_flow.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "hertzcont/model/hertz_contact.h"

namespace hertzcont {
namespace {

struct Case {
  double sigma, omega, eta0, v0;
};

VariationalResult ByCvode(const HertzContact& model, const HarmonicLoad& load, const Vector& x0,
                          double t1) {
  IntegratorOptions cvode;
  cvode.taylor_series = false;
  cvode.relative_tolerance = 1e-13;
  cvode.absolute_tolerance = 1e-15;
  return IntegrateVariational(model, load, 0u, x0, 0.0, t1, LoadSensitivity::kOmegaAndScale,
                              Vector::Ones(1), cvode, false);
}

VariationalResult BySeries(const HertzContact& model, const HarmonicLoad& load, const Vector& x0,
                           double t1, double rtol) {
  PowerLawForce law;
  EXPECT_TRUE(model.PowerLaw(0u, &law));
  IntegratorOptions options;
  options.relative_tolerance = rtol;
  options.absolute_tolerance = 1e-2 * rtol;
  return TaylorVariational(law, 1.0, load, x0, 0.0, t1, LoadSensitivity::kOmegaAndScale,
                           Vector::Ones(1), options);
}

TEST(TaylorFlow, AgreesWithCvodeOverAPeriodDownToNearGrazing) {
  // Least compressions from 1 down to 1e-6 of the static one (u = 1 + 2 eta / 3): the nearer
  // zero, the nearer the power's branch point comes to the real axis. CVODE at rtol 1e-13 is
  // the reference; at rtol 1e-12 the series was measured within 3e-11 of it in x, Phi and psi
  // (psi's omega column grows like t: it is compared relative to its size).
  const HertzContact model(0.005);
  for (const Case& c : {Case{0.013, 0.97, 0.8, 0.0}, Case{0.013, 0.97, -1.4, 0.0},
                        Case{0.05, 1.3, -1.5 + 1.5e-4, 0.0}, Case{0.0, 1.0, -1.5 + 1.5e-6, 0.0}}) {
    const HarmonicLoad load = HertzContact::Load(c.sigma > 0.0 ? c.sigma : 1e-3, c.omega);
    Vector x0(2);
    x0 << c.eta0, c.v0;
    const double period = 2.0 * std::numbers::pi / c.omega;
    const VariationalResult reference = ByCvode(model, load, x0, period);
    ASSERT_TRUE(reference.ok && !reference.stopped_at_switch) << reference.message;
    const VariationalResult series = BySeries(model, load, x0, period, 1e-12);
    ASSERT_TRUE(series.ok) << series.message << " at eta0 = " << c.eta0;
    const double psi_scale = std::max(1.0, reference.psi.cwiseAbs().maxCoeff());
    std::printf("eta0 %.6f: x %.1e, Phi %.1e, psi %.1e (relative)\n", c.eta0,
                (series.x - reference.x).cwiseAbs().maxCoeff(),
                (series.phi - reference.phi).cwiseAbs().maxCoeff(),
                (series.psi - reference.psi).cwiseAbs().maxCoeff() / psi_scale);
    EXPECT_LT((series.x - reference.x).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((series.phi - reference.phi).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((series.psi - reference.psi).cwiseAbs().maxCoeff(), 1e-10 * psi_scale);
  }
}

TEST(TaylorFlow, SensitivitiesAgreeWithCentralDifferences) {
  // Central differences with step 1e-5 are good to about h^2 |x'''| ~ 1e-9.
  const HertzContact model(0.02);
  const double omega = 0.95, sigma = 0.2, t1 = 5.0, h = 1e-5;
  Vector x0(2);
  x0 << 0.3, -0.4;
  const VariationalResult base = BySeries(model, HertzContact::Load(sigma, omega), x0, t1, 1e-13);
  ASSERT_TRUE(base.ok) << base.message;
  for (int i = 0; i < 2; ++i) {
    Vector plus = x0, minus = x0;
    plus[i] += h;
    minus[i] -= h;
    const Vector column = (BySeries(model, HertzContact::Load(sigma, omega), plus, t1, 1e-13).x -
                           BySeries(model, HertzContact::Load(sigma, omega), minus, t1, 1e-13).x) /
                          (2.0 * h);
    EXPECT_LT((column - base.phi.col(i)).cwiseAbs().maxCoeff(), 1e-8) << i;
  }
  const Vector d_omega = (BySeries(model, HertzContact::Load(sigma, omega + h), x0, t1, 1e-13).x -
                          BySeries(model, HertzContact::Load(sigma, omega - h), x0, t1, 1e-13).x) /
                         (2.0 * h);
  EXPECT_LT((d_omega - base.psi.col(0)).cwiseAbs().maxCoeff(), 1e-8);
  // The unit amplitude passed is 1, so the scale is sigma itself.
  const Vector d_sigma = (BySeries(model, HertzContact::Load(sigma + h, omega), x0, t1, 1e-13).x -
                          BySeries(model, HertzContact::Load(sigma - h, omega), x0, t1, 1e-13).x) /
                         (2.0 * h);
  EXPECT_LT((d_sigma - base.psi.col(1)).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(TaylorFlow, ConservesTheHamiltonianOfFreeVibration) {
  // Undamped and unforced, H = eta'^2/2 + 3/5 u^{5/2} - eta is constant (paper eq. 8). Over
  // ten periods the series kept it to 3e-14 relative at rtol 1e-13.
  const HertzContact model(0.0);
  HarmonicLoad load = HertzContact::Load(0.0, 1.0);
  Vector x0(2);
  x0 << -1.2, 0.0;
  const VariationalResult r = BySeries(model, load, x0, 60.0, 1e-13);
  ASSERT_TRUE(r.ok) << r.message;
  const double h0 = HertzContact::Hamiltonian(x0[0], x0[1]);
  EXPECT_NEAR(HertzContact::Hamiltonian(r.x[0], r.x[1]), h0, 1e-12 * std::abs(h0));
  // Area preserving: det Phi = 1 without damping.
  EXPECT_NEAR(r.phi.determinant(), 1.0, 1e-11);
}

TEST(TaylorFlow, DeclinesAtTheBranchPointAndTheFlowFallsBackToCvode) {
  // Starting at zero compression (a re-contact) the power's branch point sits at the start:
  // the series decline, and IntegrateVariational gives CVODE's flow instead.
  const HertzContact model(0.005);
  const HarmonicLoad load = HertzContact::Load(0.013, 1.0);
  Vector x0(2);
  x0 << -1.5 + 1e-13, 0.3;
  EXPECT_FALSE(BySeries(model, load, x0, 1.0, 1e-11).ok);
  IntegratorOptions options;
  const VariationalResult r = IntegrateVariational(model, load, 0u, x0, 0.0, 1.0,
                                                   LoadSensitivity::kNone, Vector(), options, false);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_LT((r.x - ByCvode(model, load, x0, 1.0).x).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(TaylorFlow, OrderFollowsTheTolerance) {
  EXPECT_EQ(TaylorOrder(1e-11), 14);
  EXPECT_LT(TaylorOrder(1e-6), TaylorOrder(1e-14));
  EXPECT_GE(TaylorOrder(1e-2), 8);
}

}  // namespace
}  // namespace hertzcont

namespace hertzcont {
namespace {

TEST(TaylorFlow, PassesNearGrazingMinimaAsCvodeDoes) {
  // The branch points of u^{3/2} lie ~ sqrt(u_min) off the real axis beside a minimum, and
  // only a weak part of the power is singular there: the series must shrink their steps by
  // the minimum, not by their last terms. Undamped and unforced the motion is reversible, so
  // the state two time units after (u_min, 0), with its velocity reversed, passes through
  // that minimum again after two time units. Measured: the series pass minima down to
  // u_min = 1e-6 within 2.4e-13 of CVODE in x and 7e-12 in Phi; below they hand over to
  // CVODE beside the minimum, and the composed flow agrees as closely.
  const HertzContact model(0.0);
  HarmonicLoad load = HertzContact::Load(0.0, 1.0);
  load.amplitude[0] = 0.0;
  for (double u_min : {1e-4, 1e-6, 1e-8, 1e-10, 1e-14}) {
    Vector bottom(2);
    bottom << 1.5 * (u_min - 1.0), 0.0;
    const VariationalResult half = ByCvode(model, load, bottom, 2.0);
    ASSERT_TRUE(half.ok) << half.message;
    for (double nudge : {0.0, 1e-10, 1e-7}) {
      Vector start(2);
      start << half.x[0], -half.x[1] + nudge;
      const VariationalResult reference = ByCvode(model, load, start, 3.0);
      ASSERT_TRUE(reference.ok && !reference.stopped_at_switch) << reference.message;
      const VariationalResult series = BySeries(model, load, start, 3.0, 1e-12);
      if (u_min >= 1e-6) {
        ASSERT_TRUE(series.ok) << "u_min = " << u_min << ": " << series.message;
      }
      IntegratorOptions options;
      options.relative_tolerance = 1e-12;
      options.absolute_tolerance = 1e-14;
      const VariationalResult flow = IntegrateVariational(
          model, load, 0u, start, 0.0, 3.0, LoadSensitivity::kOmegaAndScale, Vector::Ones(1),
          options, true);
      ASSERT_TRUE(flow.ok && !flow.stopped_at_switch) << flow.message;
      std::printf("u_min %.0e nudge %.0e: %s, x %.1e, Phi %.1e\n", u_min, nudge,
                  series.ok ? "series" : "series, then CVODE",
                  (flow.x - reference.x).cwiseAbs().maxCoeff(),
                  (flow.phi - reference.phi).cwiseAbs().maxCoeff());
      EXPECT_LT((flow.x - reference.x).cwiseAbs().maxCoeff(), 1e-11);
      EXPECT_LT((flow.phi - reference.phi).cwiseAbs().maxCoeff(), 1e-10);
      EXPECT_LT((flow.psi - reference.psi).cwiseAbs().maxCoeff(), 1e-10);
    }
  }
}

}  // namespace
}  // namespace hertzcont
