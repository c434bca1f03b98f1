#pragma once
/// One contact phase of an Oscillator with its sensitivities, by CVODE on the variational
/// equations: x = (q, q'), Phi = dx/dx(t0), and optionally psi = dx/dlambda for a parameter
/// lambda of the load. The contact state is held fixed; the integration can stop where a gap
/// changes sign.
#include <string>

#include "hertzcont/model/oscillator.h"
#include "hertzcont/ode/integrator_options.h"

namespace hertzcont {

/// Which load parameter psi differentiates: g = mean + scale amplitude cos(omega t).
enum class LoadParameter {
  kNone,
  kOmega,   ///< dg/domega = -t sin(omega t) load.amplitude
  kScale,   ///< dg/dscale = cos(omega t) unit_amplitude
};

struct VariationalResult {
  bool ok{};
  std::string message;
  bool stopped_at_switch{};  ///< a gap changed sign before t_end (then t_end is that time)
  double t_end{};
  Vector x;    ///< state at t_end
  Matrix phi;  ///< 2n x 2n
  Vector psi;  ///< 2n (zero for kNone)
};

/// Integrates from (t0, x0) to t1 with contact state s fixed.
VariationalResult IntegrateVariational(const Oscillator& model, const HarmonicLoad& load,
                                       ContactState s, const Vector& x0, double t0, double t1,
                                       LoadParameter parameter, const Vector& unit_amplitude,
                                       const IntegratorOptions& options, bool stop_at_switch);

}  // namespace hertzcont
