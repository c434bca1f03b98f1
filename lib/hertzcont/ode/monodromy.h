#pragma once
/// Monodromy matrix of a periodic orbit by CVODE on the variational equations: the state
/// transition matrix d x(T) / d x(0) of x = (q, q') over one forcing period T = 2 pi / omega.
/// For orbits without contact switches (an orbit that switches needs saltation matrices).
#include <complex>
#include <string>
#include <vector>

#include "hertzcont/model/oscillator.h"
#include "hertzcont/ode/integrator_options.h"

namespace hertzcont {

struct MonodromyResult {
  bool ok{};
  std::string message;
  Matrix monodromy;                                ///< 2n x 2n
  std::vector<std::complex<double>> multipliers;  ///< eigenvalues, by decreasing modulus
  Vector end_q, end_v;                             ///< state after one period (periodicity check)
};

/// Integrates from (q0, v0) at tau = 0 over one period with the contact state (q0, v0) implies;
/// reports !ok if a gap changes sign on the way or CVODE fails.
MonodromyResult Monodromy(const Oscillator& model, const HarmonicLoad& load, const Vector& q0,
                          const Vector& v0, const IntegratorOptions& options = {});

}  // namespace hertzcont
