#pragma once
/// The generic forced oscillator every solver works on, in dimensionless time tau:
///   M q'' + f(q, q', s) = g(tau),   g(tau) = load.mean + load.amplitude cos(load.omega tau),
/// where s says which unilateral contacts are open. Solvers see only this interface.
#include <cstdint>

#include "hertzcont/core/types.h"

namespace hertzcont {

/// Bit i set: unilateral contact i is open (the bodies have separated, no contact force).
using ContactState = std::uint32_t;

/// External load g(tau) = mean + amplitude cos(omega tau), dimensionless.
struct HarmonicLoad {
  Vector mean;
  Vector amplitude;
  double omega{1.0};  ///< excitation frequency over the linearised natural frequency

  Vector At(double tau) const;
};

/// A one-dof force of the form f = stiffness (offset + slope q)^exponent + damping v, valid
/// while offset + slope q > 0 (dimensionless). Models that declare it get the Taylor-series
/// variational flow (ode/taylor_flow.h).
struct PowerLawForce {
  double stiffness{1.0};
  double offset{1.0};
  double slope{1.0};
  double exponent{1.0};
  double damping{0.0};
};

/// One sample's buffers for Oscillator::NaturalForceSamples' default implementation: owned by
/// the caller (harmonic balance keeps one per problem), so the Newton loop does not allocate.
struct ForceSampleScratch {
  Vector q, v, f;
  Matrix df_dq, df_dv;
};

/// An N-degree-of-freedom oscillator M q'' + f(q, q', s) = g(tau) with optional unilateral
/// contacts. Contact i is closed while its gap function gap_i(q) > 0 and open while < 0.
class Oscillator {
 public:
  virtual ~Oscillator() = default;

  virtual int num_dofs() const = 0;
  /// The (constant, symmetric positive definite) mass matrix M.
  virtual Matrix MassMatrix() const = 0;
  /// Internal force f(q, v, s) and, when the pointers are non-null, its Jacobians.
  virtual void Force(const Vector& q, const Vector& v, ContactState s, Vector* f, Matrix* df_dq,
                     Matrix* df_dv) const = 0;

  virtual int num_contacts() const { return 0; }
  /// Gap functions (dimensionless), one per contact; gradient rows when non-null.
  virtual void Gaps(const Vector& q, Vector* gap, Matrix* dgap_dq) const;
  /// True, with both filled, when the gaps are affine in q: gap(q) = offset + gradient q
  /// (num_contacts x num_dofs). Harmonic balance then finds an orbit's least gap on one
  /// combined Fourier series, without a call per time sample.
  virtual bool AffineGaps(Vector* /*offset*/, Matrix* /*gradient*/) const { return false; }
  /// True, with *damping filled (n x n), where every gap positive (all contacts closed) makes
  /// the force f(q, 0) + damping v: harmonic balance then takes the damping term in the
  /// frequency domain and samples q alone. Used for one-dof models with AffineGaps.
  virtual bool ClosedContactDamping(Matrix* /*damping*/) const { return false; }
  /// True when that damping acts only while the contact is closed (none in flight): with one
  /// affine gap it is then damping d/dt of q clamped where the gap closes, a continuous
  /// function of time, which harmonic balance samples instead of the switched v term.
  virtual bool DampingOnlyInContact() const { return false; }
  /// True when f vanishes identically in state s: the motion M q'' = g(tau) is then integrated
  /// in closed form (free flight) instead of numerically.
  virtual bool IsForceFree(ContactState /*s*/) const { return false; }

  /// The contact state a configuration implies: open where gap < 0, and where gap == 0 with the
  /// bodies separating (gap rate < 0).
  ContactState StateAt(const Vector& q, const Vector& v) const;
  /// Force with the contact state implied by (q, v): the "natural" non-smooth force that
  /// frequency-domain methods sample at every time point (models override it to avoid the
  /// generic path's temporaries).
  virtual void NaturalForce(const Vector& q, const Vector& v, Vector* f, Matrix* df_dq,
                            Matrix* df_dv) const;
  /// NaturalForce at N samples at once: q, v and f are n x N (one column per sample); the
  /// Jacobians, where non-null, n*n x N with df_d/dq_l in row d*n + l. Outputs must already
  /// have their sizes. Harmonic balance calls this at every evaluation; models override it
  /// where a per-sample virtual call with small vectors would dominate. The default keeps
  /// one sample's vectors in *scratch (sized at the first call, so later calls allocate
  /// nothing unless the model's own NaturalForce does).
  virtual void NaturalForceSamples(const Matrix& q, const Matrix& v, Matrix* f, Matrix* df_dq,
                                   Matrix* df_dv, ForceSampleScratch* scratch) const;
  /// True, with *law filled, where a one-dof model's force in state s has the power-law form.
  virtual bool PowerLaw(ContactState /*s*/, PowerLawForce* /*law*/) const { return false; }
};

}  // namespace hertzcont
