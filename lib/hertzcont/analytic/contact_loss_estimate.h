#pragma once
/// The contact-loss threshold at small damping, from the energy balance on the free orbit that
/// just grazes (alpha = 3/2; derivation in docs/theory.md, "Contact-loss threshold at small
/// damping"): sigma_star ~ 2 zeta I / (pi a1) and omega_star ~ omega0(3/2), both with relative
/// errors O(zeta^2).
#include <numbers>

namespace hertzcont {

/// Integral of eta'^2 over one period of the grazing free orbit: 10/sqrt(3) in closed form.
inline constexpr double kGrazingDissipation = 10.0 / (std::numbers::sqrt3);
/// Fundamental amplitude a1 of the grazing free orbit. It has no closed form: measured by CVODE
/// and FFTW (ode/free_vibration.h) at rtol 1e-11..1e-13, which agree to 2e-10; checked in
/// tests/ode/free_vibration_test.cc.
inline constexpr double kGrazingFundamental = 1.38200187606;

/// The small-damping estimate of sigma_star: 2 zeta I / (pi a1) = 2.65956655... zeta.
inline constexpr double SmallDampingSigmaStar(double zeta) {
  return 2.0 * zeta * kGrazingDissipation / (std::numbers::pi * kGrazingFundamental);
}

}  // namespace hertzcont
