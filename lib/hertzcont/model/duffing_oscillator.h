#pragma once
/// The Duffing oscillator x'' + 2 zeta x' + x + gamma x^3 = g(tau), one degree of freedom, no
/// contacts. With gamma = 0 it is the linear oscillator with closed-form steady state, which is
/// why the tests run the generic solvers on it.
#include "hertzcont/model/oscillator.h"

namespace hertzcont {

class DuffingOscillator final : public Oscillator {
 public:
  /// zeta >= 0 damping ratio, gamma the cubic stiffness coefficient (any sign).
  DuffingOscillator(double zeta, double gamma);

  int num_dofs() const override { return 1; }
  Matrix MassMatrix() const override { return Matrix::Identity(1, 1); }
  void Force(const Vector& q, const Vector& v, ContactState s, Vector* f, Matrix* df_dq,
             Matrix* df_dv) const override;

 private:
  double zeta_;
  double gamma_;
};

}  // namespace hertzcont
