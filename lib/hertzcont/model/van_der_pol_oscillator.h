#pragma once
/// The forced van der Pol oscillator x'' - mu (1 - x^2) x' + x = g(tau), one degree of freedom,
/// no contacts: self-excited, so its forced orbits lose stability through a complex pair of
/// multipliers (a Neimark-Sacker bifurcation) where frequency locking ends. The tests run the
/// stability analysis on it; the Hertz contact can have no such bifurcation.
#include "hertzcont/model/oscillator.h"

namespace hertzcont {

class VanDerPolOscillator final : public Oscillator {
 public:
  /// mu > 0: the strength of the negative damping at small amplitude (dimensionless).
  explicit VanDerPolOscillator(double mu);

  int num_dofs() const override { return 1; }
  Matrix MassMatrix() const override { return Matrix::Identity(1, 1); }
  void Force(const Vector& q, const Vector& v, ContactState s, Vector* f, Matrix* df_dq,
             Matrix* df_dv) const override;

 private:
  double mu_;
};

}  // namespace hertzcont
