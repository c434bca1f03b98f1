#include "hertzcont/model/van_der_pol_oscillator.h"

#include <cmath>

#include "hertzcont/core/check.h"

namespace hertzcont {

VanDerPolOscillator::VanDerPolOscillator(double mu) : mu_(mu) {
  std::string why;
  RequireArgument(CheckField(std::isfinite(mu) && mu > 0.0, "mu", mu, "be finite and > 0", &why),
                  why);
}

void VanDerPolOscillator::Force(const Vector& q, const Vector& v, ContactState /*s*/, Vector* f,
                                Matrix* df_dq, Matrix* df_dv) const {
  const double x = q[0], y = v[0];
  if (f != nullptr) *f = Vector::Constant(1, x - mu_ * (1.0 - x * x) * y);
  if (df_dq != nullptr) *df_dq = Matrix::Constant(1, 1, 1.0 + 2.0 * mu_ * x * y);
  if (df_dv != nullptr) *df_dv = Matrix::Constant(1, 1, -mu_ * (1.0 - x * x));
}

}  // namespace hertzcont
