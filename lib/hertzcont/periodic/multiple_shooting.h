#pragma once
/// Periodic orbits by multiple shooting: the unknowns are the states x_0 .. x_{m-1} at
/// tau_i = tau_s + i T / m (fixed in forcing phase; T the orbit's period, tau_s the section),
/// the residuals r_i = x(tau_{i+1}; x_i) - x_{i+1} with x_m = x_0. Each segment is a Shooting
/// flow (contact switches and saltation included), so the Jacobian is block-cyclic: the
/// segment's monodromy Phi_i on the diagonal and -I beside it. A ContinuationProblem in
/// lambda = omega or the forcing scale, like Shooting.
#include <complex>
#include <vector>

#include "hertzcont/periodic/shooting.h"

namespace hertzcont {

class MultipleShooting final : public ContinuationProblem {
 public:
  /// segments in [1, 64]; options as Shooting's (section_time is tau_s). Throws
  /// std::invalid_argument on bad input.
  MultipleShooting(const Oscillator& model, const HarmonicLoad& load, int segments,
                   const ShootingOptions& options = {},
                   Shooting::Parameter parameter = Shooting::Parameter::kOmega);

  int segments() const { return segments_; }
  int num_unknowns() const override { return segments_ * 2 * n_; }
  /// The largest segment state, as Shooting's: the integrator's noise is relative to it.
  double ToleranceScale(const Eigen::Ref<const Vector>& u) const override {
    return u.lpNorm<Eigen::Infinity>();
  }
  bool Evaluate(const Vector& u, double lambda, Vector* residual, Matrix* jacobian_u,
                Vector* jacobian_lambda) const override;

  /// The orbit's monitors, as single shooting's from x_0 (the same orbit).
  int num_monitors() const override { return single_.num_monitors(); }
  MonitorKind monitor_kind(int i) const override { return single_.monitor_kind(i); }
  void Monitors(const Vector& u, double lambda, Vector* values) const override;

  /// Multipliers: eigenvalues of Phi_{m-1} ... Phi_0, by decreasing modulus.
  std::vector<std::complex<double>> FloquetMultipliers(const Vector& u, double lambda) const;
  /// All segment states from a state at the section (one integration over the period).
  Vector Spread(const Vector& x0, double lambda) const;
  /// Single shooting on the same orbit: its state is u's first segment, u.head(2 n).
  const Shooting& single() const { return single_; }

 private:
  // Segment i's start time and its derivative in omega (the segments are fixed in phase).
  double SegmentTime(int i, double omega, double* d_omega) const;

  Shooting single_;
  int segments_;
  int n_;
  ShootingOptions options_;
};

}  // namespace hertzcont
