#pragma once
/// Undamped free vibration of the Hertz contact measured by CVODE: the numerical backbone,
/// independent of the quadrature of analytic/exact_backbone.h.
#include "hertzcont/analytic/exact_backbone.h"
#include "hertzcont/ode/integrator_options.h"

namespace hertzcont {

/// Integrates eta'' + F(eta) = 1 from eta = -alpha, eta' = 0 through one period: eta_max where
/// eta' falls through zero, the period where it rises through zero again. Throws
/// std::invalid_argument unless 0 < alpha <= 3/2; std::runtime_error if CVODE fails.
BackbonePoint IntegratedBackbone(double alpha, const IntegratorOptions& options = {});

/// The free orbit that just grazes (alpha = 3/2) and the small-damping contact-loss threshold
/// from its energy balance (docs/theory.md, "Contact-loss threshold at small damping").
struct GrazingFreeOrbit {
  double omega0{};       ///< its frequency over omega_N
  double fundamental{};  ///< amplitude a1 of its fundamental harmonic
  double dissipation{};  ///< integral of eta'^2 over one period
  /// sigma_star / zeta as zeta -> 0: 2 dissipation / (pi a1).
  double sigma_star_per_zeta() const;
};

/// Measured by CVODE over one period, 4096 samples (trapezoid sums, spectrally accurate up to
/// the grazing minimum's algebraic singularity). Throws std::runtime_error if CVODE fails.
GrazingFreeOrbit MeasureGrazingFreeOrbit(const IntegratorOptions& options = {});

}  // namespace hertzcont
