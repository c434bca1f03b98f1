#pragma once
/// One contact phase of an Oscillator with its sensitivities, by CVODE on the variational
/// equations: x = (q, q'), Phi = dx/dx(t0), and optionally psi = dx/d(omega, scale) for the
/// two parameters of the load. The contact state is held fixed; the integration can stop where
/// a gap changes sign.
#include <string>

#include "hertzcont/model/oscillator.h"
#include "hertzcont/ode/integrator_options.h"

namespace hertzcont {

/// Whether psi is integrated. The load is g = mean + scale unit_amplitude cos(omega t), so
/// dg/domega = -t sin(omega t) load.amplitude and dg/dscale = cos(omega t) unit_amplitude.
enum class LoadSensitivity { kNone, kOmegaAndScale };

struct VariationalResult {
  bool ok{};
  std::string message;
  bool stopped_at_switch{};  ///< a gap changed sign before t_end (then t_end is that time)
  double t_end{};
  Vector x;    ///< state at t_end
  Matrix phi;  ///< 2n x 2n
  Matrix psi;  ///< 2n x 2: columns d/domega and d/dscale (zero for kNone)
};

/// Integrates from (t0, x0) to t1 with contact state s fixed.
VariationalResult IntegrateVariational(const Oscillator& model, const HarmonicLoad& load,
                                       ContactState s, const Vector& x0, double t0, double t1,
                                       LoadSensitivity sensitivity, const Vector& unit_amplitude,
                                       const IntegratorOptions& options, bool stop_at_switch);

}  // namespace hertzcont
