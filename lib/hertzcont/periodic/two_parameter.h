#pragma once
/// Periodic orbits in two load parameters, and the augmented systems continued in them: the
/// fold (jump-frequency) locus and the grazing (contact-loss) boundary in the (omega, scale)
/// plane, where scale multiplies the load's amplitude (sigma for the Hertz load).
#include <string>

#include "hertzcont/continuation/continuation_problem.h"
#include "hertzcont/core/types.h"

namespace hertzcont {

/// A periodic-orbit discretisation G(u; omega, scale) = 0 with derivatives in both parameters.
class TwoParameterPeriodic {
 public:
  virtual ~TwoParameterPeriodic() = default;
  virtual int num_unknowns() const = 0;
  /// G, dG/du (n x n) and dG/d(omega, scale) (n x 2), each where non-null.
  virtual bool EvaluateAt(const Vector& u, double omega, double scale, Vector* residual,
                          Matrix* jacobian_u, Matrix* jacobian_p) const = 0;
  /// The smallest gap over the orbit, with its gradient in u and in (omega, scale) where the
  /// gradient pointers are non-null (both or neither). False when the model has no contact or
  /// the orbit cannot be computed.
  virtual bool LeastGapAt(const Vector& u, double omega, double scale, double* gap,
                          Vector* gradient_u, Vector* gradient_p) const = 0;
  /// May refine the discretisation at an accepted point (true when it changed it).
  virtual bool AdaptOrbit(const Vector& /*u*/, AdaptPurpose /*purpose*/) { return false; }
  /// Carries a vector of the old size to the current discretisation.
  virtual Vector RemapOrbit(const Vector& v) const { return v; }
  /// As ContinuationProblem::discretisation.
  virtual int discretisation() const { return 0; }
};

/// Grazing orbits: G(u; omega, s) = 0 and least gap = 0, unknowns (u, omega), lambda = s.
/// Its branch is the contact-loss boundary s_c(omega); its folds in s are the boundary's
/// extrema (the minimum is sigma_star).
class GrazingSystem final : public ContinuationProblem {
 public:
  explicit GrazingSystem(TwoParameterPeriodic& orbit) : orbit_(orbit) {}
  int num_unknowns() const override { return orbit_.num_unknowns() + 1; }
  bool Evaluate(const Vector& z, double lambda, Vector* residual, Matrix* jacobian_u,
                Vector* jacobian_lambda) const override;
  bool Adapt(const Vector& z, double lambda, AdaptPurpose purpose) override;
  Vector Remap(const Vector& v) const override;
  int discretisation() const override { return orbit_.discretisation(); }

 private:
  TwoParameterPeriodic& orbit_;
  // Scratch reused by every Evaluate (one system per thread): matrices of ~100 kB allocated
  // and freed per call cost page faults.
  mutable Vector g_, gap_u_, gap_p_;
  mutable Matrix g_u_, g_p_;
};

/// Folds in omega: G = 0 and g = 0, where g is the bordered system's singularity test
/// [G_u b; c^T 0] [v; g] = [0; 1], unknowns (u, omega), lambda = s. Its branch is the locus of
/// the jump frequencies; its folds in s are cusps.
class FoldSystem final : public ContinuationProblem {
 public:
  /// null_vector: an approximate null vector of G_u at the start (the fold's tangent); z0 =
  /// (u, omega) and sigma0 the start, used to tell whether the orbit has a gap to monitor.
  FoldSystem(TwoParameterPeriodic& orbit, const Vector& null_vector, const Vector& z0,
             double sigma0);
  int num_unknowns() const override { return orbit_.num_unknowns() + 1; }
  bool Evaluate(const Vector& z, double lambda, Vector* residual, Matrix* jacobian_u,
                Vector* jacobian_lambda) const override;
  /// Monitor 0: the fold orbit's least gap (where the model has contacts), so that the driver
  /// locates where the jump starts from an orbit that loses contact.
  int num_monitors() const override { return has_gap_ ? 1 : 0; }
  MonitorKind monitor_kind(int) const override { return MonitorKind::kGrazing; }
  void Monitors(const Vector& z, double lambda, Vector* values) const override;
  /// Re-centres the bordering vectors on the current null vectors (and follows H changes).
  bool Adapt(const Vector& z, double lambda, AdaptPurpose purpose) override;
  Vector Remap(const Vector& v) const override;
  int discretisation() const override { return orbit_.discretisation(); }

 private:
  // The test function g with the right and left null vectors v, w of the bordered system.
  bool Test(const Matrix& g_u, double* g, Vector* v, Vector* w) const;
  TwoParameterPeriodic& orbit_;
  Vector b_, c_;
  bool has_gap_ = false;
  // Scratch reused by every Evaluate, as in GrazingSystem.
  mutable Vector f_;
  mutable Matrix f_u_, f_p_, shifted_u_, shifted_p_, bordered_;
};

}  // namespace hertzcont
