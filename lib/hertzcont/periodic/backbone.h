#pragma once
/// The undamped backbone of the Hertz contact by the two periodic solvers, the period (or the
/// frequency) an unknown: independent of the quadrature (analytic/exact_backbone.h) and of
/// the stop-condition measurement (ode/free_vibration.h).
#include "hertzcont/analytic/exact_backbone.h"
#include "hertzcont/ode/integrator_options.h"
#include "hertzcont/periodic/harmonic_balance.h"

namespace hertzcont {

/// Shooting on the free motion from eta = -alpha, eta' = 0: the period T solves
/// x(T) = x(0) by Gauss-Newton (dx(T)/dT = f(x(T))), starting from multiple scales.
/// eta_max is located the same way at the half period. converged is false if Newton or CVODE
/// fails. Throws std::invalid_argument unless 0 < alpha <= 3/2.
BackbonePoint ShootingBackbone(double alpha, const IntegratorOptions& options = {});

/// Harmonic balance of the free motion: the orbit is even about its compression minimum, so
/// eta = c0 + sum a_k cos(k phi) with omega unknown, closed by eta(0) = -alpha. H adapts to
/// options.truncation_tolerance (algebraic convergence at alpha = 3/2, where the orbit
/// grazes). converged is false if Newton fails. Throws std::invalid_argument on bad input.
BackbonePoint HarmonicBalanceBackbone(double alpha, const HarmonicBalanceOptions& options = {});

}  // namespace hertzcont
