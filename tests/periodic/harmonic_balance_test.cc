#include "hertzcont/periodic/harmonic_balance.h"
#include "hertzcont/periodic/frequency_response.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <complex>
#include <numbers>
#include <stdexcept>

#include "hertzcont/continuation/continue.h"
#include "hertzcont/model/duffing_oscillator.h"
#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/ode/monodromy.h"
#include "hertzcont/ode/steady_state.h"

namespace hertzcont {
namespace {

// Two masses on cubic springs, coupled: exercises the off-diagonal Jacobian blocks and a
// non-identity mass matrix.
class TwoMassChain final : public Oscillator {
 public:
  int num_dofs() const override { return 2; }
  Matrix MassMatrix() const override { return (Matrix(2, 2) << 1.0, 0.0, 0.0, 2.0).finished(); }
  void Force(const Vector& q, const Vector& v, ContactState, Vector* f, Matrix* dq,
             Matrix* dv) const override {
    const double s = q[1] - q[0];
    if (f != nullptr) {
      *f = Vector(2);
      (*f)[0] = q[0] + 0.3 * q[0] * q[0] * q[0] - (s + 0.2 * s * s * s) + 0.02 * v[0];
      (*f)[1] = s + 0.2 * s * s * s + 0.05 * (v[1] - v[0]) + 0.01 * v[1];
    }
    if (dq != nullptr) {
      const double ks = 1.0 + 0.6 * s * s;
      *dq = Matrix(2, 2);
      (*dq) << 1.0 + 0.9 * q[0] * q[0] + ks, -ks, -ks, ks;
    }
    if (dv != nullptr) {
      *dv = Matrix(2, 2);
      (*dv) << 0.02, 0.0, -0.05, 0.06;
    }
  }
};

Vector V1(double x) { return Vector::Constant(1, x); }

// N unit masses on hardening springs g(s) = s + 0.2 s^3 between neighbours (the first one
// grounded), light viscous damping: each degree of freedom couples only to its neighbours, so
// the harmonic-balance Jacobian is block-tridiagonal.
class SpringChain final : public Oscillator {
 public:
  explicit SpringChain(int masses) : n_(masses) {}
  int num_dofs() const override { return n_; }
  Matrix MassMatrix() const override { return Matrix::Identity(n_, n_); }
  void Force(const Vector& q, const Vector& v, ContactState, Vector* f, Matrix* dq,
             Matrix* dv) const override {
    if (f != nullptr) *f = 0.05 * v;
    if (dq != nullptr) *dq = Matrix::Zero(n_, n_);
    if (dv != nullptr) *dv = 0.05 * Matrix::Identity(n_, n_);
    for (int i = 0; i < n_; ++i) {  // spring i joins mass i - 1 (or the ground) to mass i
      const double s = q[i] - (i > 0 ? q[i - 1] : 0.0);
      const double g = s + 0.2 * s * s * s, k = 1.0 + 0.6 * s * s;
      if (f != nullptr) {
        (*f)[i] += g;
        if (i > 0) (*f)[i - 1] -= g;
      }
      if (dq != nullptr) {
        (*dq)(i, i) += k;
        if (i > 0) {
          (*dq)(i - 1, i - 1) += k;
          (*dq)(i, i - 1) -= k;
          (*dq)(i - 1, i) -= k;
        }
      }
    }
  }

 private:
  int n_;
};

void ExpectJacobiansMatchFiniteDifferences(const HarmonicBalance& hb, const Vector& u,
                                           double lambda) {
  Vector r, jl;
  Matrix j;
  ASSERT_TRUE(hb.Evaluate(u, lambda, &r, &j, &jl));
  const double h = 1e-6;
  // Central differences: truncation h^2 |R'''| / 6 ~ 1e-12, rounding eps |R| / h ~ 1e-10.
  for (int i = 0; i < u.size(); ++i) {
    Vector up = u, um = u, rp, rm;
    up[i] += h;
    um[i] -= h;
    hb.Evaluate(up, lambda, &rp, nullptr, nullptr);
    hb.Evaluate(um, lambda, &rm, nullptr, nullptr);
    EXPECT_LT(((rp - rm) / (2 * h) - j.col(i)).lpNorm<Eigen::Infinity>(), 1e-8) << "column " << i;
  }
  Vector rp, rm;
  hb.Evaluate(u, lambda + h, &rp, nullptr, nullptr);
  hb.Evaluate(u, lambda - h, &rm, nullptr, nullptr);
  EXPECT_LT(((rp - rm) / (2 * h) - jl).lpNorm<Eigen::Infinity>(), 1e-8);
}

TEST(HarmonicBalanceOptions, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(HarmonicBalanceOptions{}.IsValid(&why)) << why;
  HarmonicBalanceOptions bad;
  bad.samples_per_harmonic = 2;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("samples_per_harmonic = 2"), std::string::npos);
}

TEST(HarmonicBalance, DecouplesOnlyHarmonicsFarAboveTheirResonance) {
  // coupled_harmonics = 12: above harmonic 12 and above 4 / omega (where |1 - k^2 omega^2|
  // >= 15, far above the force's coupling) the factorisations keep each harmonic's own block.
  const HertzContact model(0.005);
  HarmonicBalanceOptions options;
  options.harmonics = 20;
  options.adaptive = false;
  EXPECT_EQ(HarmonicBalance(model, HertzContact::Load(0.013, 0.0), options).coupled_unknowns(1.0),
            17);  // the default, 8
  options.coupled_harmonics = 12;
  const HarmonicBalance hb(model, HertzContact::Load(0.013, 0.0), options);
  EXPECT_EQ(hb.coupled_unknowns(1.0), 25);
  EXPECT_EQ(hb.coupled_unknowns(0.25), 33);                // 4 / omega = 16 harmonics kept
  EXPECT_EQ(hb.coupled_unknowns(0.2), hb.num_unknowns());  // 20: all of them
  options.harmonics = 12;
  EXPECT_EQ(HarmonicBalance(model, HertzContact::Load(0.013, 0.0), options).coupled_unknowns(1.0),
            25);
  options.harmonics = 20;
  options.coupled_harmonics = 0;
  EXPECT_EQ(HarmonicBalance(model, HertzContact::Load(0.013, 0.0), options).coupled_unknowns(1.0),
            41);
  // A 1:2 subharmonic's series is in omega / 2: at omega = 2 the guard asks for 4.
  options.coupled_harmonics = 12;
  options.subharmonic = 2;
  EXPECT_EQ(HarmonicBalance(model, HertzContact::Load(0.013, 0.0), options).coupled_unknowns(2.0),
            25);
  // Two dofs: their harmonics interleave by dof, not in the trailing pairs: nothing decoupled.
  const TwoMassChain chain;
  options.subharmonic = 1;
  const HarmonicBalance two(
      chain, HarmonicLoad{Vector::Zero(2), (Vector(2) << 0.1, 0.0).finished(), 0.0}, options);
  EXPECT_EQ(two.coupled_unknowns(1.0), two.num_unknowns());
  HarmonicBalanceOptions bad;
  bad.coupled_harmonics = -1;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("coupled_harmonics = -1"), std::string::npos) << why;
}

// Amplitudes of the Hertz force's harmonics (closed contact, without damping) on the orbit
// u by the trapezoidal rule on 4096 phases, spectrally exact for this analytic force and
// independent of the AFT's transforms.
std::vector<double> HertzForceHarmonics(const HarmonicBalance& hb, const Vector& u, int highest) {
  constexpr int kPhases = 4096;
  std::vector<std::complex<double>> sums(static_cast<size_t>(highest) + 1);
  for (int j = 0; j < kPhases; ++j) {
    const double phi = 2.0 * std::numbers::pi * j / kPhases;
    const double force = std::pow(1.0 + 2.0 * hb.SeriesValue(u, 0, phi) / 3.0, 1.5);
    for (int k = 0; k <= highest; ++k)
      sums[static_cast<size_t>(k)] += force * std::polar(1.0, -k * phi);
  }
  std::vector<double> amplitudes;
  for (const auto& sum : sums) amplitudes.push_back(2.0 * std::abs(sum) / kPhases);
  return amplitudes;
}

TEST(HarmonicBalance, AliasEstimateReadsAndExtrapolatesTheForceHarmonicItNames) {
  // The benchmark curve's jump-down fold, its hardest orbit, at H = 19 (the most of the
  // curve; its path has found that fold at 19 and at 20). The estimate and the quadrature
  // below read the same series, so the fold's state is taken at 19 harmonics (truncated,
  // when found at more) rather than solved again: at a fold Newton at fixed omega is singular.
  FrequencyResponseOptions options;
  options.stability = false;
  const FrequencyResponse r = HertzFrequencyResponse(0.013, 0.005, options);
  ASSERT_EQ(r.folds.size(), 2u);
  const ResponseEvent& fold = r.folds[0];
  ASSERT_GE(fold.state.size(), 39);
  const HertzContact model(0.005);
  HarmonicBalance hb(model, HertzContact::Load(0.013, 0.0));
  const int h = 19;
  hb.SetHarmonics(h);
  ASSERT_EQ(hb.num_samples(), 128);
  const Vector state = hb.Remap(fold.state);
  // With 64 samples the nearest alias is harmonic 64 - 19 = 45; the estimate takes the
  // largest of 44-46 (pairs of neighbours).
  const std::vector<double> exact = HertzForceHarmonics(hb, state, 46);
  const double nearest = std::max({exact[44], exact[45], exact[46]});
  // Read at 128 samples, where harmonic 45 is aliased only by harmonic 83. 1e-4: the FFT's
  // rounding, about 1e-16 of the force's mean (1), is 3e-6 of these harmonics (~3e-11).
  const double read = hb.AliasEstimate(state, fold.omega, h, 64);
  EXPECT_NEAR(read / nearest, 1.0, 1e-4) << read << " against " << nearest;
  // Extrapolated at 64 samples from harmonics 21 and 29 (measured 8 % high). The harmonics'
  // decay ratio drifts from 0.62 at k = 15 to 0.71 at 45: a geometric extrapolation from the
  // same two harmonics had been 2.9x low.
  hb.SetHarmonics(h, 64);
  const double extrapolated = hb.AliasEstimate(state, fold.omega, h, 64);
  EXPECT_NEAR(extrapolated / exact[45], 1.0, 0.25) << extrapolated << " against " << exact[45];
  // Below a tenth of the truncation tolerance (1e-9): the curve keeps 64 samples here.
  EXPECT_LT(extrapolated, 1e-10);
  // Fewer than three samples per harmonic, or an orbit of another size, are refused.
  EXPECT_THROW(hb.AliasEstimate(state, fold.omega, h, 3 * h - 1), std::invalid_argument);
  EXPECT_THROW(hb.AliasEstimate(Vector::Zero(5), fold.omega, h, 64), std::invalid_argument);
  EXPECT_THROW(hb.SetHarmonics(h, 3 * h - 1), std::invalid_argument);
}

TEST(HarmonicBalance, HertzJacobianMatchesFiniteDifferences) {
  const HertzContact model(0.01);
  HarmonicBalanceOptions options;
  options.harmonics = 7;
  for (auto parameter : {HarmonicBalance::Parameter::kOmega,
                         HarmonicBalance::Parameter::kForcingScale}) {
    const HarmonicBalance hb(model, HertzContact::Load(0.02, 0.97), options, parameter);
    Vector u = hb.LinearGuess(V1(0.0), parameter == HarmonicBalance::Parameter::kOmega ? 0.97 : 0.02);
    u[1] = 0.8;  // a large, rich orbit: every harmonic couples
    u[3] = 0.1;
    u[4] = -0.05;
    u[6] = 0.02;
    ExpectJacobiansMatchFiniteDifferences(
        hb, u, parameter == HarmonicBalance::Parameter::kOmega ? 0.97 : 0.02);
  }
}

// A linear spring whose stiffness derivative is `bad` (NaN or infinite) where q > 0.5: the
// force itself stays finite there.
class BadStiffness final : public Oscillator {
 public:
  explicit BadStiffness(double bad) : bad_(bad) {}
  int num_dofs() const override { return 1; }
  Matrix MassMatrix() const override { return Matrix::Identity(1, 1); }
  void Force(const Vector& q, const Vector& /*v*/, ContactState /*s*/, Vector* f, Matrix* df_dq,
             Matrix* df_dv) const override {
    if (f != nullptr) *f = q;
    if (df_dq != nullptr) *df_dq = Matrix::Constant(1, 1, q[0] > 0.5 ? bad_ : 1.0);
    if (df_dv != nullptr) *df_dv = Matrix::Zero(1, 1);
  }

 private:
  double bad_;
};

TEST(HarmonicBalance, ANonFiniteJacobianIsReportedAsNotEvaluated) {
  // The Jacobian's finiteness is decided from its tabulated spectra (O(H)), not entry by
  // entry: a NaN or an infinity among the stiffness samples must still make Evaluate fail,
  // while the residual alone, which is finite, evaluates.
  HarmonicLoad load{Vector::Zero(1), Vector::Constant(1, 0.1), 1.0};
  HarmonicBalanceOptions options;
  options.harmonics = 8;
  options.adaptive = false;
  options.hill_harmonics = 0;
  for (const double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    const BadStiffness model(bad);
    const HarmonicBalance hb(model, load, options);
    Vector u = Vector::Zero(hb.num_unknowns()), r, jl;
    Matrix j;
    EXPECT_TRUE(hb.Evaluate(u, 0.9, &r, &j, &jl)) << bad;  // q = 0 everywhere: finite
    u[1] = 1.0;  // q = cos(phi) exceeds 0.5 on part of the orbit
    EXPECT_TRUE(hb.Evaluate(u, 0.9, &r, nullptr, nullptr)) << bad;
    EXPECT_FALSE(hb.Evaluate(u, 0.9, &r, &j, &jl)) << bad;
  }
}

TEST(HarmonicBalance, MultiDofJacobianMatchesFiniteDifferences) {
  const TwoMassChain model;
  const HarmonicLoad load{Vector::Zero(2), (Vector(2) << 0.1, 0.0).finished(), 0.0};
  HarmonicBalanceOptions options;
  options.harmonics = 5;
  const HarmonicBalance hb(model, load, options);
  Vector u = hb.LinearGuess(Vector::Zero(2), 0.8);
  for (int i = 0; i < u.size(); ++i) u[i] += 0.05 * std::sin(1.0 + i);
  ExpectJacobiansMatchFiniteDifferences(hb, u, 0.8);
}

TEST(HarmonicBalance, SparseAndDenseBorderedSolvesTraceTheSameChainBranch) {
  // 24 masses, H = 12: 600 unknowns, 12 % of the bordered matrix nonzero, so the default
  // options factorise it by sparse LU; with sparse_above = 0 by dense LU. The two runs must
  // take the same steps to the same points (both solves are exact to rounding; measured
  // agreement to ~1e-13).
  const SpringChain model(24);
  HarmonicLoad load{Vector::Zero(24), Vector::Zero(24), 0.0};
  load.amplitude[23] = 0.05;
  HarmonicBalanceOptions h;
  h.harmonics = 12;
  h.adaptive = false;
  h.hill_harmonics = 0;
  const auto run = [&](int sparse_above) {
    HarmonicBalance hb(model, load, h);
    ContinuationOptions c;
    c.lambda_min = 0.30;
    c.lambda_max = 0.31;
    c.sparse_above = sparse_above;
    return Continue(hb, hb.LinearGuess(Vector::Zero(24), 0.30), 0.30, c);
  };
  const Branch sparse = run(400), dense = run(0);
  ASSERT_TRUE(sparse.summary.ok()) << sparse.summary.BriefReport();
  ASSERT_TRUE(dense.summary.ok()) << dense.summary.BriefReport();
  ASSERT_EQ(sparse.points.size(), dense.points.size());
  ASSERT_GE(sparse.points.size(), 3u);
  std::printf("chain branch: %zu points, sparse LU %.3f s, dense LU %.3f s\n",
              sparse.points.size(), sparse.summary.seconds, dense.summary.seconds);
  for (size_t i = 0; i < sparse.points.size(); ++i) {
    EXPECT_NEAR(sparse.points[i].lambda, dense.points[i].lambda, 1e-11);
    EXPECT_LT((sparse.points[i].u - dense.points[i].u).lpNorm<Eigen::Infinity>(), 1e-10);
    EXPECT_EQ(sparse.points[i].orientation, dense.points[i].orientation);
  }
}

// The Hertz contact with its declarations chosen: without the affine gaps, harmonic balance
// finds the least gap through the model's Gaps at every sample (the generic path), and
// without the closed-contact damping it samples the damping with q'.
class ForwardingHertz final : public Oscillator {
 public:
  // affine: declare AffineGaps (as HertzContact does); declared_damping >= 0: declare that
  // closed-contact damping (HertzContact's own is 2 zeta), < 0: none.
  ForwardingHertz(double zeta, bool affine, double declared_damping)
      : hertz_(zeta), affine_(affine), declared_damping_(declared_damping) {}
  int num_dofs() const override { return 1; }
  Matrix MassMatrix() const override { return hertz_.MassMatrix(); }
  void Force(const Vector& q, const Vector& v, ContactState s, Vector* f, Matrix* dq,
             Matrix* dv) const override {
    hertz_.Force(q, v, s, f, dq, dv);
  }
  int num_contacts() const override { return 1; }
  void Gaps(const Vector& q, Vector* gap, Matrix* dgap_dq) const override {
    hertz_.Gaps(q, gap, dgap_dq);
  }
  bool AffineGaps(Vector* offset, Matrix* gradient) const override {
    return affine_ && hertz_.AffineGaps(offset, gradient);
  }
  bool ClosedContactDamping(Matrix* damping) const override {
    if (declared_damping_ < 0.0) return false;
    *damping = Matrix::Constant(1, 1, declared_damping_);
    return true;
  }
  void NaturalForceSamples(const Matrix& q, const Matrix& v, Matrix* f, Matrix* df_dq,
                           Matrix* df_dv, ForceSampleScratch* scratch) const override {
    hertz_.NaturalForceSamples(q, v, f, df_dq, df_dv, scratch);
  }

 private:
  HertzContact hertz_;
  bool affine_;
  double declared_damping_;
};

// The window [0.9, 1] of the Hertz curve at zeta = 0.005, without stability: at sigma = 0.013
// the contact stays closed (least gap 0.03), at 0.0255 it is lost near the resonance.
FrequencyResponse WindowCurve(double sigma) {
  FrequencyResponseOptions options;
  options.omega_min = 0.9;
  options.omega_max = 1.0;
  options.stability = false;
  return HertzFrequencyResponse(sigma, 0.005, options);
}

TEST(HarmonicBalance, AffineGapsGiveTheSameLeastGapAsTheGenericPath) {
  // Along the benchmark curve (contact kept, its least gap down to 0.03) and a curve that
  // loses contact: the least gap on the combined series equals the generic path's, which
  // asks the model at every sample and along the Newton iteration, to rounding; and it lies
  // at or below the least of 4096 evaluations of the series (by at most the grid's error,
  // q'' (pi / 4096)^2 / 2 < 1e-6).
  for (const double sigma : {0.013, 0.0255}) {
    const FrequencyResponse r = WindowCurve(sigma);
    ASSERT_TRUE(r.ok()) << r.BriefReport();
    const HertzContact affine_model(0.005);
    const ForwardingHertz opaque_model(0.005, false, -1.0);
    HarmonicBalance affine(affine_model, HertzContact::Load(sigma, 0.0));
    HarmonicBalance opaque(opaque_model, HertzContact::Load(sigma, 0.0));
    int losses = 0;
    for (const ResponsePoint& p : r.points) {
      const int h = (static_cast<int>(p.harmonics.size()) - 1) / 2;
      affine.SetHarmonics(h);
      opaque.SetHarmonics(h);
      const double a = affine.Summarize(p.harmonics, p.omega).min_gap;
      const double o = opaque.Summarize(p.harmonics, p.omega).min_gap;
      EXPECT_NEAR(a, o, 1e-14) << sigma << " " << p.omega;
      Vector monitors;
      affine.Monitors(p.harmonics, p.omega, &monitors);
      EXPECT_NEAR(monitors[0], a, 1e-14);  // the monitor locates it on the series itself
      double grid = INFINITY;
      for (int j = 0; j < 4096; ++j) {
        grid = std::min(grid, affine.SeriesValue(p.harmonics, 0, 2.0 * std::numbers::pi * j / 4096));
      }
      grid = 1.0 + 2.0 * grid / 3.0;
      EXPECT_LE(a, grid + 1e-15);
      EXPECT_GE(a, grid - 1e-6);
      losses += a < 0.0;
    }
    EXPECT_EQ(losses > 0, sigma > 0.02) << sigma;
  }
}

TEST(HarmonicBalance, ClosedContactDampingInTheFrequencyDomainMatchesTheSampledDamping) {
  // Where the contact stays closed, HertzContact's damping is added as 2 zeta omega D u
  // instead of being sampled with q'. Against the generic path (ForwardingHertz without the
  // declarations samples q' and the damping): residual, Jacobian and d/d omega at every
  // closed orbit of the benchmark curve and of a curve that loses contact, to rounding
  // (measured 2.2e-16; 1e-14 allows the FFT's N eps). A declared damping 1e-7 off moves the
  // residual by about 1e-7 |D u| 2 zeta omega (6e-11 measured at the closed curve's least),
  // so the path is taken and its term checked. Where the contact opens, a model that declares
  // only the closed-contact damping (not DampingOnlyInContact) is sampled as before; the Hertz
  // contact's clamped term is checked in the next tests.
  for (const double sigma : {0.013, 0.0255}) {
    const FrequencyResponse r = WindowCurve(sigma);
    ASSERT_TRUE(r.ok()) << r.BriefReport();
    const HertzContact hertz(0.005);
    const ForwardingHertz sampled_model(0.005, false, -1.0);
    const ForwardingHertz off_model(0.005, true, 0.01 * (1.0 + 1e-7));
    HarmonicBalance apart(hertz, HertzContact::Load(sigma, 0.0));
    HarmonicBalance sampled(sampled_model, HertzContact::Load(sigma, 0.0));
    HarmonicBalance off(off_model, HertzContact::Load(sigma, 0.0));
    double largest = 0.0, off_by = INFINITY;
    for (const ResponsePoint& p : r.points) {
      const int h = (static_cast<int>(p.harmonics.size()) - 1) / 2;
      apart.SetHarmonics(h);
      sampled.SetHarmonics(h);
      off.SetHarmonics(h);
      Vector ra, rs, ro, la, ls;
      Matrix ja, js;
      ASSERT_TRUE(apart.Evaluate(p.harmonics, p.omega, &ra, &ja, &la));
      ASSERT_TRUE(sampled.Evaluate(p.harmonics, p.omega, &rs, &js, &ls));
      ASSERT_TRUE(off.Evaluate(p.harmonics, p.omega, &ro, nullptr, nullptr));
      if (p.contact_loss) {
        EXPECT_EQ((ro - rs).lpNorm<Eigen::Infinity>(), 0.0) << p.omega;  // sampled alike
      } else {
        largest =
            std::max({largest, (ra - rs).lpNorm<Eigen::Infinity>(),
                      (ja - js).lpNorm<Eigen::Infinity>(), (la - ls).lpNorm<Eigen::Infinity>()});
        off_by = std::min(off_by, (ro - ra).lpNorm<Eigen::Infinity>());
      }
    }
    std::printf("sigma %g: largest difference %.1e, declared 1e-7 off: %.1e\n", sigma, largest, off_by);
    EXPECT_LT(largest, 1e-14) << sigma;
    if (sigma < 0.02) {
      EXPECT_GT(off_by, 1e-11) << sigma;
    }
  }
}

// An orbit of amplitude 2.2 about eta = 0.3 (gap closed where eta > -3/2): the contact opens
// for a fifth of the period (6 of 32 samples at H = 7).
Vector OpeningOrbit(const HarmonicBalance& hb) {
  Vector u = Vector::Zero(hb.num_unknowns());
  u[0] = 0.3;
  u[1] = 2.2;
  u[2] = 0.4;
  u[3] = -0.3;
  u[4] = 0.1;
  u[6] = 0.05;
  return u;
}

TEST(HarmonicBalance, HertzJacobianMatchesFiniteDifferencesWhereTheContactOpens) {
  // The damping there is 2 zeta d/dt of eta clamped at -3/2 (DampingOnlyInContact): its
  // Jacobian omega D T(V), not omega T(V) D, with the switch's motion in the difference. The
  // central differences straddle no sample's switch (the nearest sample lies 0.026 from it).
  const HertzContact model(0.05);
  HarmonicBalanceOptions options;
  options.harmonics = 7;
  options.adaptive = false;
  for (auto parameter :
       {HarmonicBalance::Parameter::kOmega, HarmonicBalance::Parameter::kForcingScale}) {
    const HarmonicBalance hb(model, HertzContact::Load(0.3, 0.9), options, parameter);
    const Vector u = OpeningOrbit(hb);
    ASSERT_LT(hb.Summarize(u, 0.9).eta_min, -1.5);
    ExpectJacobiansMatchFiniteDifferences(
        hb, u, parameter == HarmonicBalance::Parameter::kOmega ? 0.9 : 0.3);
  }
}

TEST(HarmonicBalance, ASampleCrossingTheSwitchMovesTheResidualContinuously) {
  // Shifting the orbit so that one sample crosses eta = -3/2, by 2e-9: the clamped damping
  // moves the residual by that times its derivative (measured 1.9e-9), where the damping
  // sampled with the switch jumps by about 2 zeta |eta'| over N at the sample (1.1e-2). The
  // jumps had left harmonic balance no orbit in narrow windows of omega in contact loss
  // (sigma = 0.4, zeta = 0.02 near 0.7: none in (0.69965, 0.70014) at H = 128).
  const HertzContact hertz(0.05);
  const ForwardingHertz switched(0.05, false, -1.0);  // the generic, sampled path
  HarmonicBalanceOptions options;
  options.harmonics = 7;
  options.adaptive = false;
  const HarmonicBalance clamped_hb(hertz, HertzContact::Load(0.3, 0.0), options);
  const HarmonicBalance switched_hb(switched, HertzContact::Load(0.3, 0.0), options);
  Vector u = OpeningOrbit(clamped_hb);
  // The sample nearest the switch, from the series at the N sample phases.
  const int n = clamped_hb.num_samples();
  double nearest = INFINITY;
  for (int j = 0; j < n; ++j) {
    const double phi = 2.0 * std::numbers::pi * j / n;
    double q = u[0];
    for (int k = 1; k <= 7; ++k)
      q += u[2 * k - 1] * std::cos(k * phi) + u[2 * k] * std::sin(k * phi);
    if (std::abs(q + 1.5) < std::abs(nearest)) nearest = q + 1.5;
  }
  ASSERT_LT(std::abs(nearest), 0.5);
  const auto jump = [&](const HarmonicBalance& hb) {
    Vector below = u, above = u, rb, ra;
    below[0] -= nearest + 1e-9;
    above[0] -= nearest - 1e-9;
    EXPECT_TRUE(hb.Evaluate(below, 0.9, &rb, nullptr, nullptr));
    EXPECT_TRUE(hb.Evaluate(above, 0.9, &ra, nullptr, nullptr));
    return (ra - rb).lpNorm<Eigen::Infinity>();
  };
  const double clamped_jump = jump(clamped_hb), switched_jump = jump(switched_hb);
  std::printf("residual change across the switch: clamped %.1e, switched %.1e\n", clamped_jump,
              switched_jump);
  EXPECT_LT(clamped_jump, 1e-7);
  EXPECT_GT(switched_jump, 1e-5);
}

TEST(HarmonicBalance, LinearOscillatorIsExact) {
  // x'' + 2 zeta x' + x = A cos(omega tau): the one-harmonic closed form, to rounding.
  const double zeta = 0.05, amplitude = 0.1, omega = 0.9;
  const DuffingOscillator model(zeta, 0.0);
  HarmonicBalanceOptions options;
  options.harmonics = 4;
  const HarmonicBalance hb(model, HarmonicLoad{V1(0.0), V1(amplitude), 0.0}, options);
  Vector u = Vector::Zero(hb.num_unknowns());
  ASSERT_TRUE(SolveAtFixedLambda(hb, omega, &u));
  const std::complex<double> x = amplitude / std::complex<double>(1 - omega * omega, 2 * zeta * omega);
  EXPECT_NEAR(u[1], x.real(), 1e-15);
  EXPECT_NEAR(u[2], -x.imag(), 1e-15);
  EXPECT_NEAR(u.tail(u.size() - 3).lpNorm<Eigen::Infinity>(), 0.0, 1e-15);
}

TEST(HarmonicBalance, DuffingFoldsSatisfyTheClosedFormFoldConditions) {
  // With one harmonic, HB of x'' + 2 zeta x' + x + gamma x^3 = A cos(omega tau) is exactly
  //   G(s, omega) = s [(1 - omega^2 + 3 gamma s / 4)^2 + (2 zeta omega)^2] - A^2 = 0,  s = a^2,
  // (x^3 brings cos 3 phi, which 16 samples keep off the first harmonic), and its folds are
  // where dG/ds = 0 as well. The continuation's located folds must satisfy both equations.
  const double zeta = 0.02, gamma = 0.1, amplitude = 0.05;
  const DuffingOscillator model(zeta, gamma);
  HarmonicBalanceOptions options;
  options.harmonics = 1;
  options.min_harmonics = 1;
  options.adaptive = false;
  options.hill_harmonics = 0;
  HarmonicBalance hb(model, HarmonicLoad{V1(0.0), V1(amplitude), 0.0}, options);
  ContinuationOptions continuation;
  continuation.lambda_min = 0.5;
  continuation.lambda_max = 2.0;
  const Branch branch = Continue(hb, hb.LinearGuess(V1(0.0), 0.5), 0.5, continuation);
  ASSERT_TRUE(branch.summary.ok()) << branch.summary.BriefReport();
  int folds = 0;
  for (const Event& e : branch.events) {
    if (e.type != EventType::kFold) continue;
    ++folds;
    const double w = e.point.lambda;
    const double s = e.point.u[1] * e.point.u[1] + e.point.u[2] * e.point.u[2];
    const double detuning = 1 - w * w + 0.75 * gamma * s;
    const double g = s * (detuning * detuning + 4 * zeta * zeta * w * w) - amplitude * amplitude;
    const double dg_ds = detuning * detuning + 4 * zeta * zeta * w * w + 1.5 * gamma * s * detuning;
    EXPECT_NEAR(g, 0.0, 1e-13);
    // dG/ds vanishes linearly in the arclength bracket (1e-9): scale 1, so 1e-8.
    EXPECT_NEAR(dg_ds, 0.0, 1e-8) << "fold at omega = " << w;
  }
  EXPECT_EQ(folds, 2);  // hardening: the resonance leans right, two folds above omega = 1
}

TEST(HarmonicBalance, HertzOrbitsMatchCvodeSteadyStates) {
  // Independent check on both stable branches of the benchmark curve: start CVODE on the HB
  // orbit and let it settle (a wrong start would drift to the true orbit at the rate
  // exp(-zeta T) per period, which the steady-state estimate measures). HB to 1e-9
  // truncation, CVODE steady state to 1e-9: agreement 1e-7 demanded (measured 3e-10).
  const double sigma = 0.013, zeta = 0.005;
  const HertzContact model(zeta);
  HarmonicBalanceOptions options;
  HarmonicBalance hb(model, HertzContact::Load(sigma, 0.0), options);
  ContinuationOptions continuation;
  continuation.lambda_min = 0.9;
  continuation.lambda_max = 1.02;
  continuation.locate_events = false;
  const Branch branch = Continue(hb, hb.LinearGuess(V1(0.0), 0.9), 0.9, continuation);
  ASSERT_TRUE(branch.summary.ok()) << branch.summary.BriefReport();
  int lower = 0, upper = 0;
  for (const BranchPoint& p : branch.points) {
    if (p.monitors[1] >= 0.0) continue;  // unstable: CVODE cannot settle on it
    hb.SetHarmonics((static_cast<int>(p.u.size()) - 1) / 2, p.discretisation);
    const OrbitSummary s = hb.Summarize(p.u, p.lambda);
    const Vector q0 = V1(hb.SeriesValue(p.u, 0, 0.0));
    const Vector v0 = V1(p.lambda * hb.SeriesValue(p.u, 0, 0.0, 1));
    SteadyStateOptions steady;
    steady.samples_per_period = 512;
    const PeriodicResponse r =
        FindSteadyState(model, HertzContact::Load(sigma, p.lambda), q0, v0, steady);
    ASSERT_TRUE(r.summary.converged()) << r.summary.BriefReport();
    EXPECT_NEAR(s.eta_min, r.q0_min, 1e-7) << p.lambda;
    EXPECT_NEAR(s.eta_max, r.q0_max, 1e-7) << p.lambda;
    EXPECT_NEAR(s.ft_rms, r.force_harmonics.rms_fluctuation, 1e-7) << p.lambda;
    EXPECT_NEAR(s.amp_h1, r.q0_harmonics.Amplitude(1), 1e-7) << p.lambda;
    EXPECT_NEAR(s.mean_load, 1.0, 1e-10);  // the invariant, on the HB orbit itself
    (s.amp_h1 > 0.8 ? upper : lower) += 1;
  }
  EXPECT_GE(lower, 2);
  EXPECT_GE(upper, 2);
}

TEST(HarmonicBalance, ShiftInvertHillExponentsAreTheDenseSpectrums) {
  // The default finds the exponents nearest zero by shift-invert Arnoldi; the whole spectrum
  // of the companion matrix is the reference. At every point of the benchmark curve and of
  // the paper's rig curve (contact loss between two grazing orbits, H up to 128) they must be
  // the same exponents to rounding (measured: 1.3e-14 and 6.5e-14).
  struct Case {
    double sigma, zeta, omega_min, omega_max;
  };
  for (const Case c : {Case{0.013, 0.005, 0.85, 1.1},
                       Case{0.0254558441227157, 0.0086333360033677, 0.9, 1.0}}) {
    const HertzContact model(c.zeta);
    FrequencyResponseOptions options;
    options.omega_min = c.omega_min;
    options.omega_max = c.omega_max;
    const FrequencyResponse r = HertzFrequencyResponse(c.sigma, c.zeta, options);
    ASSERT_TRUE(r.ok()) << r.BriefReport();
    for (const ResponsePoint& p : r.points) {
      HarmonicBalanceOptions dense;
      dense.harmonics = (static_cast<int>(p.harmonics.size()) - 1) / 2;
      dense.adaptive = false;
      dense.hill_method = HillMethod::kDense;
      const HarmonicBalance hb(model, HertzContact::Load(c.sigma, 0.0), dense);
      const auto reference = hb.FloquetExponents(p.harmonics, p.omega);
      ASSERT_EQ(reference.size(), p.exponents.size()) << p.omega;
      for (const auto& mu : reference) {
        double nearest = INFINITY;
        for (const auto& nu : p.exponents) nearest = std::min(nearest, std::abs(mu - nu));
        EXPECT_LT(nearest, 1e-11) << "sigma = " << c.sigma << ", omega = " << p.omega;
      }
    }
  }
  // Two degrees of freedom, a non-identity mass matrix and coupled damping: four exponents,
  // the shift-inverted operator through M.
  const TwoMassChain chain;
  const HarmonicLoad load{Vector::Zero(2), (Vector(2) << 0.05, 0.0).finished(), 0.0};
  HarmonicBalanceOptions options;
  options.hill_harmonics = 12;
  HarmonicBalance hb(chain, load, options);
  HarmonicBalanceOptions dense_options = options;
  dense_options.hill_method = HillMethod::kDense;
  HarmonicBalance dense(chain, load, dense_options);
  ContinuationOptions continuation;
  continuation.lambda_min = 0.3;
  continuation.lambda_max = 1.6;
  continuation.locate_events = false;
  const Branch branch =
      Continue(hb, hb.LinearGuess(Vector::Zero(2), 0.3), 0.3, continuation);
  ASSERT_TRUE(branch.summary.ok()) << branch.summary.BriefReport();
  for (const BranchPoint& p : branch.points) {
    const int harmonics = (static_cast<int>(p.u.size()) / 2 - 1) / 2;
    hb.SetHarmonics(harmonics);
    dense.SetHarmonics(harmonics);
    const auto fast = hb.FloquetExponents(p.u, p.lambda);
    const auto reference = dense.FloquetExponents(p.u, p.lambda);
    ASSERT_EQ(fast.size(), 4u);
    ASSERT_EQ(reference.size(), 4u);
    for (const auto& mu : reference) {
      double nearest = INFINITY;
      for (const auto& nu : fast) nearest = std::min(nearest, std::abs(mu - nu));
      EXPECT_LT(nearest, 1e-11) << "two masses, omega = " << p.lambda;
    }
  }
  // Arnoldi did the work wherever it was tried (with four Krylov vectors per wanted value
  // instead of six it fell back at 41 of these points).
  EXPECT_EQ(hb.hill_fallbacks(), 0);
}

TEST(HarmonicBalance, HillExponentsMatchCvodeFloquetMultipliers) {
  // Along the benchmark curve, on the stable branches and on the unstable middle one:
  // multipliers exp(mu T) from Hill's method against the eigenvalues of the monodromy matrix
  // integrated by CVODE from the HB orbit. The middle branch is unstable, so CVODE's
  // trajectory drifts off it; over one period it stays within the orbit's accuracy.
  const double sigma = 0.013, zeta = 0.005;
  const HertzContact model(zeta);
  HarmonicBalanceOptions options;
  options.hill_harmonics = 24;
  HarmonicBalance hb(model, HertzContact::Load(sigma, 0.0), options);
  ContinuationOptions continuation;
  continuation.lambda_min = 0.93;
  continuation.lambda_max = 1.0;
  continuation.locate_events = false;
  const Branch branch = Continue(hb, hb.LinearGuess(V1(0.0), 0.93), 0.93, continuation);
  ASSERT_TRUE(branch.summary.ok());
  int unstable = 0;
  for (const BranchPoint& p : branch.points) {
    hb.SetHarmonics((static_cast<int>(p.u.size()) - 1) / 2, p.discretisation);
    const auto exponents = hb.FloquetExponents(p.u, p.lambda);
    ASSERT_EQ(exponents.size(), 2u);
    const double period = 2 * std::numbers::pi / p.lambda;
    IntegratorOptions tight;
    tight.relative_tolerance = 1e-12;
    tight.absolute_tolerance = 1e-14;
    const MonodromyResult m =
        Monodromy(model, HertzContact::Load(sigma, p.lambda), V1(hb.SeriesValue(p.u, 0, 0.0)),
                  V1(p.lambda * hb.SeriesValue(p.u, 0, 0.0, 1)), tight);
    ASSERT_TRUE(m.ok) << m.message;
    std::vector<std::complex<double>> hill{std::exp(exponents[0] * period),
                                           std::exp(exponents[1] * period)};
    std::sort(hill.begin(), hill.end(),
              [](const auto& a, const auto& b) { return std::abs(a) > std::abs(b); });
    // Largest modulus first in both; a complex pair has equal moduli, so compare the pair's
    // modulus and the real parts' sum (the trace), which pair-order does not affect.
    EXPECT_NEAR(std::abs(hill[0]), std::abs(m.multipliers[0]), 1e-6) << p.lambda;
    EXPECT_NEAR((hill[0] + hill[1]).real(), (m.multipliers[0] + m.multipliers[1]).real(), 1e-6)
        << p.lambda;
    // Liouville: the product of the multipliers is exp(-2 zeta T) in contact.
    EXPECT_NEAR(std::abs(m.multipliers[0] * m.multipliers[1]), std::exp(-2 * zeta * period), 1e-9);
    const bool hill_stable = exponents[0].real() < 0.0;
    const bool cvode_stable = std::abs(m.multipliers[0]) < 1.0;
    EXPECT_EQ(hill_stable, cvode_stable) << p.lambda;
    unstable += !cvode_stable;
  }
  EXPECT_GT(unstable, 2);  // the middle branch was sampled
}

}  // namespace
}  // namespace hertzcont
