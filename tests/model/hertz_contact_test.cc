#include "hertzcont/model/hertz_contact.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "hertzcont/model/duffing_oscillator.h"

namespace hertzcont {
namespace {

Vector V1(double x) { return Vector::Constant(1, x); }

TEST(HertzContact, ForceIsHertzPlusViscousInContactAndZeroInFlight) {
  const HertzContact model(0.01);
  Vector f;
  model.Force(V1(0.0), V1(0.0), 0, &f, nullptr, nullptr);
  EXPECT_DOUBLE_EQ(f[0], 1.0);  // static equilibrium: F(0) = 1 balances the static load
  model.Force(V1(0.75), V1(0.5), 0, &f, nullptr, nullptr);
  EXPECT_DOUBLE_EQ(f[0], std::pow(1.5, 1.5) + 2.0 * 0.01 * 0.5);
  model.Force(V1(-1.6), V1(-0.3), 1u, &f, nullptr, nullptr);
  EXPECT_EQ(f[0], 0.0);
  EXPECT_TRUE(model.IsForceFree(1u));
  EXPECT_FALSE(model.IsForceFree(0));
}

TEST(HertzContact, TaylorExpansionMatchesPaperEquation5) {
  // (1 + 2 eta/3)^{3/2} = 1 + eta + eta^2/6 - eta^3/54 + O(eta^4); the eta^4 coefficient is
  // binom(3/2, 4) (2/3)^4 = (9/384) (16/81) = 1/216, so the remainder over eta^4 tends to
  // 1/216; the eta^5 term (binom(3/2, 5) (2/3)^5 = -1/648) shifts it by 1.5e-5 at |eta| = 0.01.
  for (double eta : {1e-2, -1e-2}) {
    const double taylor = 1.0 + eta + eta * eta / 6.0 - eta * eta * eta / 54.0;
    EXPECT_NEAR((HertzContact::ElasticForce(eta) - taylor) / std::pow(eta, 4), 1.0 / 216.0, 3e-5);
  }
}

TEST(HertzContact, AnalyticJacobianMatchesFiniteDifferences) {
  const HertzContact model(0.02);
  for (double eta : {-1.2, -0.3, 0.0, 0.8, 1.4}) {
    for (double v : {-0.7, 0.0, 0.4}) {
      Vector f, fp, fm;
      Matrix dq, dv;
      model.Force(V1(eta), V1(v), 0, &f, &dq, &dv);
      const double h = 1e-6;
      model.Force(V1(eta + h), V1(v), 0, &fp, nullptr, nullptr);
      model.Force(V1(eta - h), V1(v), 0, &fm, nullptr, nullptr);
      // Central differences: truncation ~ h^2 F''' / 6 < 1e-11 away from eta = -3/2.
      EXPECT_NEAR(dq(0, 0), (fp[0] - fm[0]) / (2 * h), 1e-8) << eta;
      model.Force(V1(eta), V1(v + h), 0, &fp, nullptr, nullptr);
      model.Force(V1(eta), V1(v - h), 0, &fm, nullptr, nullptr);
      EXPECT_NEAR(dv(0, 0), (fp[0] - fm[0]) / (2 * h), 1e-8);
    }
  }
}

TEST(HertzContact, GapAndContactStateFollowCompression) {
  const HertzContact model(0.0);
  Vector gap;
  Matrix gradient;
  model.Gaps(V1(-1.5), &gap, &gradient);
  EXPECT_DOUBLE_EQ(gap[0], 0.0);
  EXPECT_DOUBLE_EQ(gradient(0, 0), 2.0 / 3.0);
  EXPECT_EQ(model.StateAt(V1(-1.0), V1(-1.0)), 0u);
  EXPECT_EQ(model.StateAt(V1(-1.6), V1(1.0)), 1u);
  // At zero compression the velocity decides: separating bodies are open, approaching closed.
  EXPECT_EQ(model.StateAt(V1(-1.5), V1(-0.1)), 1u);
  EXPECT_EQ(model.StateAt(V1(-1.5), V1(0.1)), 0u);
  EXPECT_EQ(model.StateAt(V1(-1.5), V1(0.0)), 0u);
}

TEST(HertzContact, ContactLoadIsZeroInFlight) {
  const HertzContact model(0.05);
  EXPECT_DOUBLE_EQ(model.ContactLoad(0.3, -0.2), std::pow(1.2, 1.5) - 0.02);
  EXPECT_EQ(model.ContactLoad(-1.7, 0.4), 0.0);
}

TEST(HertzContact, HamiltonianRateIsMinusDampingPower) {
  // dH/dtau = eta' (eta'' + F - 1) = -2 zeta eta'^2 along the unforced motion (paper eq. 16).
  const double zeta = 0.03;
  const HertzContact model(zeta);
  const double eta = 0.4, v = -0.6, dt = 1e-6;
  Vector f;
  model.Force(V1(eta), V1(v), 0, &f, nullptr, nullptr);
  const double a = 1.0 - f[0];
  const double h_plus = HertzContact::Hamiltonian(eta + v * dt + 0.5 * a * dt * dt, v + a * dt);
  const double h_minus = HertzContact::Hamiltonian(eta - v * dt + 0.5 * a * dt * dt, v - a * dt);
  EXPECT_NEAR((h_plus - h_minus) / (2 * dt), -2.0 * zeta * v * v, 1e-7);
}

TEST(HertzContact, RejectsNegativeOrNonFiniteDamping) {
  EXPECT_THROW(HertzContact(-1e-3), std::invalid_argument);
  EXPECT_THROW(HertzContact(NAN), std::invalid_argument);
  try {
    HertzContact bad(-0.5);
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "zeta = -0.5 must be finite and >= 0");
  }
}

TEST(DuffingOscillator, AnalyticJacobianMatchesFiniteDifferences) {
  const DuffingOscillator model(0.1, -0.3);
  Vector f, fp, fm;
  Matrix dq, dv;
  model.Force(V1(0.7), V1(0.2), 0, &f, &dq, &dv);
  const double h = 1e-6;
  model.Force(V1(0.7 + h), V1(0.2), 0, &fp, nullptr, nullptr);
  model.Force(V1(0.7 - h), V1(0.2), 0, &fm, nullptr, nullptr);
  EXPECT_NEAR(dq(0, 0), (fp[0] - fm[0]) / (2 * h), 1e-8);
  EXPECT_DOUBLE_EQ(dv(0, 0), 0.2);
  EXPECT_EQ(model.num_contacts(), 0);
}

}  // namespace
}  // namespace hertzcont

namespace hertzcont {
namespace {

TEST(HertzContact, NaturalForceAgreesWithTheGenericContactState) {
  const HertzContact model(0.03);
  for (double eta : {-1.7, -1.5, -1.2, 0.4}) {
    for (double v : {-0.5, 0.0, 0.5}) {
      Vector fast, generic;
      Matrix dq_fast, dq_generic;
      model.NaturalForce(Vector::Constant(1, eta), Vector::Constant(1, v), &fast, &dq_fast, nullptr);
      model.Force(Vector::Constant(1, eta), Vector::Constant(1, v),
                  model.StateAt(Vector::Constant(1, eta), Vector::Constant(1, v)), &generic,
                  &dq_generic, nullptr);
      EXPECT_EQ(fast[0], generic[0]) << eta << " " << v;
      EXPECT_EQ(dq_fast(0, 0), dq_generic(0, 0));
    }
  }
}

}  // namespace
}  // namespace hertzcont
