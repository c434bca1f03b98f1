#pragma once
/// A one-parameter family of nonlinear equations F(u, lambda) = 0, F: R^n x R -> R^n, the only
/// thing the continuation driver knows. Periodic-orbit discretisations implement it.
#include <string>

#include "hertzcont/core/types.h"

namespace hertzcont {

/// Kind of a scalar test function whose sign changes mark events along a branch.
/// kPeriodDoubling: a test function that changes sign where a Floquet multiplier crosses -1.
enum class MonitorKind { kGrazing, kStability, kPeriodDoubling, kOther };

/// What an adapted point is for: a branch point may be coarsened; an event point (a fold, a
/// grazing orbit) is only ever refined, being located on its segment's discretisation.
enum class AdaptPurpose { kBranchPoint, kEventPoint };

class ContinuationProblem {
 public:
  virtual ~ContinuationProblem() = default;

  virtual int num_unknowns() const = 0;
  /// Residual F and, where the pointers are non-null, dF/du (n x n) and dF/dlambda. Returns
  /// false when F cannot be evaluated at (u, lambda); outputs are then unspecified.
  virtual bool Evaluate(const Vector& u, double lambda, Vector* residual, Matrix* jacobian_u,
                        Vector* jacobian_lambda) const = 0;

  /// True when the residual alone costs far less than with its Jacobian (harmonic balance: an
  /// FFT pair against an O(n^3) factorisation) and is exact to rounding: the corrector then
  /// takes chord steps with a factorisation it holds (ContinuationOptions::chord_contraction),
  /// and the predictor adds the branch's curvature from the last two tangents. A residual
  /// that carries an integrator's noise (shooting) says false.
  virtual bool CheapResidual() const { return false; }

  /// The size of u that the corrector's tolerance is relative to: Newton converges once its
  /// correction is below newton_tolerance x max(1, ToleranceScale(u)). A residual carrying an
  /// integrator's relative noise (shooting) gives |u|; the default keeps the tolerance
  /// absolute.
  virtual double ToleranceScale(const Eigen::Ref<const Vector>& /*u*/) const { return 1.0; }

  /// How many leading unknowns the driver's factorisations keep coupled at lambda; the rest come
  /// in pairs whose Jacobian rows are dominated by their own 2 x 2 block (harmonic balance's
  /// high harmonics: 1 - k^2 omega^2 on the diagonal). A factorisation then keeps only those
  /// blocks and the lambda column in their rows and costs what the leading unknowns' does;
  /// chord steps from it contract as fast, and every tangent is refined with the exact
  /// Jacobian. num_unknowns() (the default): none decoupled.
  virtual int coupled_unknowns(double /*lambda*/) const { return num_unknowns(); }

  /// Scalar test functions located by the driver where they change sign (e.g. eta_min + 3/2).
  virtual int num_monitors() const { return 0; }
  virtual MonitorKind monitor_kind(int /*i*/) const { return MonitorKind::kOther; }
  virtual void Monitors(const Vector& /*u*/, double /*lambda*/, Vector* values) const {
    values->resize(0);
  }

  /// Called on each accepted point and each located event: may refine the discretisation
  /// (and change n). Returns true when it changed it; Remap() then carries vectors of the old
  /// size to the new one.
  virtual bool Adapt(const Vector& /*u*/, double /*lambda*/,
                     AdaptPurpose /*purpose*/ = AdaptPurpose::kBranchPoint) {
    return false;
  }
  virtual Vector Remap(const Vector& v) const { return v; }
  /// Whether Adapt(u, lambda) would change the discretisation at this branch point: the
  /// driver then skips the tangent at the old one, which the change discards. (false: no
  /// hint, the tangent is made in any case.)
  virtual bool WouldAdapt(const Vector& /*u*/, double /*lambda*/) const { return false; }
  /// What identifies the discretisation beside num_unknowns() (0: nothing; harmonic balance:
  /// its time samples, which Adapt may change at the same size). Points record it.
  virtual int discretisation() const { return 0; }
};

}  // namespace hertzcont
