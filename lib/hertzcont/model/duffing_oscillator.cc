#include "hertzcont/model/duffing_oscillator.h"

#include <cmath>

#include "hertzcont/core/check.h"

namespace hertzcont {

DuffingOscillator::DuffingOscillator(double zeta, double gamma) : zeta_(zeta), gamma_(gamma) {
  std::string why;
  RequireArgument(CheckField(std::isfinite(zeta) && zeta >= 0.0, "zeta", zeta,
                             "be finite and >= 0", &why),
                  why);
  RequireArgument(CheckField(std::isfinite(gamma), "gamma", gamma, "be finite", &why), why);
}

void DuffingOscillator::Force(const Vector& q, const Vector& v, ContactState /*s*/, Vector* f,
                              Matrix* df_dq, Matrix* df_dv) const {
  const double x = q[0];
  if (f != nullptr) *f = Vector::Constant(1, x + gamma_ * x * x * x + 2.0 * zeta_ * v[0]);
  if (df_dq != nullptr) *df_dq = Matrix::Constant(1, 1, 1.0 + 3.0 * gamma_ * x * x);
  if (df_dv != nullptr) *df_dv = Matrix::Constant(1, 1, 2.0 * zeta_);
}

}  // namespace hertzcont
