#pragma once
/// The variational flow of a one-dof oscillator with a power-law force (PowerLawForce) by
/// Taylor series of fixed order and adaptive step: the same x, Phi and psi as
/// IntegrateVariational, at a fraction of CVODE's cost for these small systems (docs/theory.md
/// §11). Dimensionless time and state.
#include "hertzcont/ode/variational.h"

namespace hertzcont {

/// Integrates from (t0, x0) to t1, with the contact closed throughout. Returns ok = false
/// where series do not suit: ahead lies a zero of the power's base offset + slope q (its
/// branch point: contact loss), or the steps collapse beside a minimum that nearly grazes.
/// Then t_end, x, phi and psi say how far it came (t_end = t0: not at all), and callers go on
/// with CVODE.
VariationalResult TaylorVariational(const PowerLawForce& law, double mass,
                                    const HarmonicLoad& load, const Vector& x0, double t0,
                                    double t1, LoadSensitivity sensitivity,
                                    const Vector& unit_amplitude, const IntegratorOptions& options);

/// The series order used for a relative tolerance: the cost per unit time, order^2 over the
/// step's fraction tolerance^(1/order) of the convergence radius, is least near -ln(tol)/2.
int TaylorOrder(double relative_tolerance);

}  // namespace hertzcont
