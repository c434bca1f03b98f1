#pragma once
/// Options of the CVODE time integration.
#include <string>

namespace hertzcont {

enum class MultistepMethod { kAdams, kBdf };

struct IntegratorOptions {
  double relative_tolerance{1e-11};  ///< CVODE rtol
  double absolute_tolerance{1e-13};  ///< CVODE atol, in units of the state (eta, eta')
  long max_steps{2000000};           ///< steps per Advance() call
  /// Adams (non-stiff, the default: the contact oscillator is not stiff) or BDF.
  MultistepMethod method{MultistepMethod::kAdams};
  /// Variational flows of power-law models (the Hertz contact) by Taylor series where they
  /// suit, CVODE elsewhere (ode/taylor_flow.h); false: CVODE throughout.
  bool taylor_series{true};
  /// Integrate the load f[0] and its square along the solution (TimeIntegrator::LoadIntegral):
  /// exact across contact switches, where uniform samples of the load are only O(1/N).
  bool load_integrals{false};

  bool IsValid(std::string* why) const;
};

}  // namespace hertzcont
