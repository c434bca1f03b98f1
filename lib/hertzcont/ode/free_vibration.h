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

}  // namespace hertzcont
