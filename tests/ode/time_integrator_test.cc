#include "hertzcont/ode/time_integrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "hertzcont/analytic/contact_loss_estimate.h"
#include "hertzcont/analytic/exact_backbone.h"
#include "hertzcont/model/duffing_oscillator.h"
#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/ode/free_vibration.h"

namespace hertzcont {
namespace {

// A free mass M q'' = g(tau) with no contact: CVODE integrates it numerically, which makes it
// an independent reference for the closed-form flight of the Hertz contact.
class FreeMass final : public Oscillator {
 public:
  int num_dofs() const override { return 1; }
  Matrix MassMatrix() const override { return Matrix::Identity(1, 1); }
  void Force(const Vector&, const Vector&, ContactState, Vector* f, Matrix* dq,
             Matrix* dv) const override {
    if (f != nullptr) *f = Vector::Zero(1);
    if (dq != nullptr) *dq = Matrix::Zero(1, 1);
    if (dv != nullptr) *dv = Matrix::Zero(1, 1);
  }
};

Vector V1(double x) { return Vector::Constant(1, x); }

StopCondition VelocityCrossing(int direction) {
  return StopCondition{[](double, const Vector&, const Vector& v) { return v[0]; }, direction};
}

TEST(IntegratorOptions, DefaultsAreValidAndBadOnesAreNamed) {
  std::string why;
  EXPECT_TRUE(IntegratorOptions{}.IsValid(&why)) << why;
  IntegratorOptions bad;
  bad.relative_tolerance = 0.0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_EQ(why, "relative_tolerance = 0 must lie in [1e-15, 1e-2]");
  const HertzContact model(0.0);
  EXPECT_THROW(TimeIntegrator(model, HertzContact::Load(0.0, 1.0), bad), std::invalid_argument);
}

TEST(TimeIntegrator, HamiltonianIsConservedOnAFreeRun) {
  // Undamped, unforced: H (eq. 8) is an exact invariant; CVODE's local error control at
  // rtol = 1e-11 lets it drift by about rtol per period at most (measured: ~1e-12 over 40
  // periods), so 40 periods must keep |H - H0| below 40 rtol.
  const HertzContact model(0.0);
  IntegratorOptions options;
  TimeIntegrator integrator(model, HertzContact::Load(0.0, 1.0), options);
  const double alpha = 1.2;
  integrator.Reset(0.0, V1(-alpha), V1(0.0));
  const double h0 = BackboneEnergy(alpha);
  double worst = 0.0;
  for (int j = 1; j <= 40 * 32; ++j) {
    ASSERT_EQ(integrator.Advance(j * 2.0 * M_PI / 32), AdvanceStatus::kReachedEnd);
    const OscillatorState& s = integrator.state();
    worst = std::max(worst, std::abs(HertzContact::Hamiltonian(s.q[0], s.v[0]) - h0));
  }
  EXPECT_LT(worst, 40 * options.relative_tolerance);
}

TEST(TimeIntegrator, MeasuredPeriodMatchesExactBackbone) {
  // The period and maximum from velocity roots of a CVODE free run against the quadrature of
  // eq. 8-11: two independent computations. CVODE at rtol 1e-11 gives about 1e-11 relative.
  for (double alpha : {0.05, 0.1, 0.3, 0.6, 0.9, 1.2, 1.4, 1.5}) {
    const BackbonePoint integrated = IntegratedBackbone(alpha);
    const BackbonePoint exact = ExactBackbone(alpha);
    EXPECT_LT(std::abs(integrated.period - exact.period) / exact.period, 1e-9) << alpha;
    EXPECT_NEAR(integrated.eta_max, exact.eta_max, 1e-9) << alpha;
  }
}

TEST(TimeIntegrator, GrazingFreeOrbitMatchesItsClosedFormAndConstants) {
  // The dissipation integral of the grazing free orbit is 10/sqrt(3) in closed form
  // (docs/theory.md): the CVODE trapezoid sum over 4096 samples reaches it to ~1e-9 at rtol
  // 1e-13 (the spread over rtol 1e-11..1e-13 is 1.3e-9). Its fundamental, which has no
  // closed form, must match the constant the small-damping estimate uses, to that spread.
  IntegratorOptions tight;
  tight.relative_tolerance = 1e-13;
  tight.absolute_tolerance = 1e-15;
  const GrazingFreeOrbit orbit = MeasureGrazingFreeOrbit(tight);
  EXPECT_NEAR(orbit.dissipation, 10.0 / std::sqrt(3.0), 3e-9);
  EXPECT_NEAR(orbit.fundamental, kGrazingFundamental, 3e-10);
  EXPECT_NEAR(orbit.omega0, ExactBackbone(1.5).omega0, 1e-11);
  EXPECT_NEAR(orbit.sigma_star_per_zeta(), SmallDampingSigmaStar(1.0), 1e-9);
}

TEST(TimeIntegrator, StopConditionHonoursDirection) {
  // x'' + x = 0 from x = 1: v = -sin(tau) rises through 0 at pi and falls through 0 at 2 pi.
  // A root's time error is the velocity's global error over the unit acceleration there:
  // CVODE at rtol 1e-11 accumulates ~1e-10 over a period (measured 1.2e-10), hence 5e-10.
  const DuffingOscillator model(0.0, 0.0);
  const HarmonicLoad load{V1(0.0), V1(0.0), 1.0};
  TimeIntegrator integrator(model, load);
  integrator.Reset(0.0, V1(1.0), V1(0.0));
  const StopCondition rising = VelocityCrossing(+1);
  ASSERT_EQ(integrator.Advance(10.0, nullptr, &rising), AdvanceStatus::kStopped);
  EXPECT_NEAR(integrator.state().tau, M_PI, 5e-10);
  const StopCondition falling = VelocityCrossing(-1);
  ASSERT_EQ(integrator.Advance(10.0, nullptr, &falling), AdvanceStatus::kStopped);
  EXPECT_NEAR(integrator.state().tau, 2 * M_PI, 5e-10);
  EXPECT_EQ(integrator.Advance(11.0), AdvanceStatus::kReachedEnd);
  EXPECT_NEAR(integrator.state().q[0], std::cos(11.0), 1e-9);
}

TEST(TimeIntegrator, FlightMatchesClosedFormAndRecontactTime) {
  // Take-off at zero compression with separating velocity; the flight eta'' = 1 + sigma cos is
  // integrated in closed form. Reference: CVODE on the free mass at rtol 1e-13, stopped where
  // eta + 3/2 rises through zero (its time error is about rtol times the flight time).
  const double sigma = 0.4, omega = 1.3, tau0 = 0.3, v0 = -0.8;
  const HertzContact model(0.02);
  const HarmonicLoad load = HertzContact::Load(sigma, omega);
  TimeIntegrator integrator(model, load);
  integrator.Reset(tau0, V1(kContactLossEta), V1(v0));
  ASSERT_EQ(integrator.state().contacts, 1u);

  const FreeMass free_mass;
  IntegratorOptions tight;
  tight.relative_tolerance = 1e-13;
  tight.absolute_tolerance = 1e-15;
  TimeIntegrator reference(free_mass, load, tight);
  reference.Reset(tau0, V1(kContactLossEta), V1(v0));

  // Mid-flight state.
  ASSERT_EQ(integrator.Advance(tau0 + 0.5), AdvanceStatus::kReachedEnd);
  ASSERT_EQ(reference.Advance(tau0 + 0.5), AdvanceStatus::kReachedEnd);
  EXPECT_NEAR(integrator.state().q[0], reference.state().q[0], 1e-12);
  EXPECT_NEAR(integrator.state().v[0], reference.state().v[0], 1e-12);

  std::vector<SwitchEvent> events;
  ASSERT_EQ(integrator.Advance(tau0 + 4.0, &events), AdvanceStatus::kReachedEnd);
  ASSERT_GE(events.size(), 1u);
  EXPECT_EQ(events[0].kind, SwitchKind::kRecontact);
  const StopCondition landing{[](double, const Vector& q, const Vector&) { return q[0] + 1.5; },
                              +1};
  ASSERT_EQ(reference.Advance(tau0 + 10.0, nullptr, &landing), AdvanceStatus::kStopped);
  EXPECT_NEAR(events[0].tau, reference.state().tau, 1e-10);
  EXPECT_NEAR(events[0].v[0], reference.state().v[0], 1e-10);
  EXPECT_NEAR(events[0].q[0], kContactLossEta, 1e-14);
  EXPECT_GT(events[0].v[0], 0.0);
}

TEST(TimeIntegrator, ForcedContactLossAlternatesLossAndRecontact) {
  // Strong forcing near resonance drives the sphere into repeated flights.
  const HertzContact model(0.05);
  TimeIntegrator integrator(model, HertzContact::Load(0.5, 0.8));
  integrator.Reset(0.0, V1(0.0), V1(0.0));
  std::vector<SwitchEvent> events;
  ASSERT_EQ(integrator.Advance(200.0, &events), AdvanceStatus::kReachedEnd);
  ASSERT_GE(events.size(), 4u);
  for (size_t i = 0; i < events.size(); ++i) {
    const SwitchEvent& e = events[i];
    EXPECT_EQ(e.kind, i % 2 == 0 ? SwitchKind::kContactLoss : SwitchKind::kRecontact);
    // CVODE's root is located to ~1e-13 in time; eta there is within rtol of -3/2.
    EXPECT_NEAR(e.q[0], kContactLossEta, 1e-9);
    if (e.kind == SwitchKind::kContactLoss) {
      EXPECT_LT(e.v[0], 0.0);
    } else {
      EXPECT_GT(e.v[0], 0.0);
    }
    if (i > 0) {
      EXPECT_GT(e.tau, events[i - 1].tau);
    }
  }
}

}  // namespace
}  // namespace hertzcont
