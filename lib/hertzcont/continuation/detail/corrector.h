#pragma once
// Internal to the continuation driver (not installed): the Newton corrector on the bordered
// system [F_u F_lambda; t^T], the workspace it shares with the tangents and event location,
// and the tangents it leaves. Used by continue.cc and events.cc.
#include <algorithm>
#include <cmath>

#include "hertzcont/continuation/branch.h"
#include "hertzcont/continuation/continuation_options.h"
#include "hertzcont/continuation/continuation_problem.h"
#include "hertzcont/core/bordered_lu.h"
#include "hertzcont/core/types.h"

namespace hertzcont::detail {

// Buffers of the Newton and tangent solves, sized once per discretisation (no allocation in
// the Newton loop), and the provenance of the factorisation they hold.
struct Workspace {
  int n = -1;
  Vector u, residual, jacobian_lambda, rhs, unit, delta;
  Matrix jacobian, bordered;
  BorderedLu lu;
  int evaluations = 0, factorisations = 0;
  // The factorisation is of [F_u F_lambda; border^T] at some earlier iterate. `drift`: how
  // far the steps since have moved the iterate from that point (sum of the steps' inf-norms;
  // infinite when it was made in another corrector). null_vector: the null vector of its
  // [F_u F_lambda] (unit, border . null_vector > 0), computed when first needed.
  bool factored = false;
  // Whether `jacobian` is the one factorised (else an evaluation since, at another iterate).
  bool jacobian_factorised = false;
  Vector border, null_vector;
  bool null_known = false;
  double drift = 0.0;
  // The quasi-Newton steps since the factorisation (columns 0..history-1) and their squared
  // norms: Broyden's updates of its inverse, kept as the steps themselves.
  Matrix steps;
  Vector step_norms;
  int history = 0;

  void Resize(int size) {
    factored = false;
    history = 0;
    if (size == n) return;
    n = size;
    u.resize(n);
    residual.resize(n);
    jacobian_lambda.resize(n);
    jacobian.resize(n, n);
    rhs.resize(n + 1);
    unit.resize(n + 1);
    delta.resize(n + 1);
    lu.Reserve(n + 1);
    steps.resize(n + 1, 16);
    step_norms.resize(16);
  }
};

// Newton convergence test from the observed contraction: with theta = |d_k| / |d_(k-1)| < 1
// the remaining error is at most |d_k| theta / (1 - theta).
struct NewtonMonitor {
  double tolerance;
  double previous = INFINITY;
  int iteration = 0;

  enum Verdict { kContinue, kConverged, kDiverged };
  Verdict Update(double step) {
    ++iteration;
    const double theta = step / previous;
    const double last = previous;
    previous = step;
    if (!std::isfinite(step)) return kDiverged;
    if (step <= 0.1 * tolerance) return kConverged;
    if (iteration >= 2) {
      // Residuals computed by an integrator carry its noise, and Newton stalls at the floor it
      // sets: a stall after a step within ten tolerances is convergence to that floor. (At
      // light damping the inverse Jacobian amplifies the noise some 400-fold: shooting's
      // grazing system at zeta = 0.002 wandered between 3e-10 and 6e-10 at a 1e-10
      // tolerance, which a bound of three tolerances refused.)
      if (theta >= 1.0 && last <= 10.0 * tolerance && step <= 30.0 * tolerance) return kConverged;
      if (theta >= 1.0 && iteration >= 3) return kDiverged;
      if (theta < 1.0 && step * theta / (1.0 - theta) <= tolerance) return kConverged;
    }
    return kContinue;
  }
};

// Newton's tolerance at u: options.newton_tolerance, relative to the problem's scale of u.
inline double NewtonTolerance(const ContinuationProblem& problem,
                              const ContinuationOptions& options,
                              const Eigen::Ref<const Vector>& u) {
  return options.newton_tolerance * std::max(1.0, problem.ToleranceScale(u));
}

// A non-finite Jacobian needs no O(n^2) check here: it makes the Newton step (or the tangent)
// non-finite, which the corrector treats as divergence.
bool Evaluate(const ContinuationProblem& problem, Workspace& ws, const Vector& y);

// Newton on {F(y) = 0, t . (y - y_pred) = 0} from y = y_pred. For problems whose residual is
// cheap next to a factorisation (ContinuationProblem::CheapResidual), quasi-Newton steps keep
// the factorisation held (the last point's, or this corrector's), with Broyden's updates, while
// each contracts by options.chord_contraction or better; a slower one brings a fresh
// factorisation. *iterations counts factorisations plus a quarter of the quasi-Newton steps
// (the step controller's measure of the corrector's work).
// An iterate further than max_distance from the predictor ends the corrector as failed.
bool Correct(const ContinuationProblem& problem, Workspace& ws, const Vector& t,
             const Vector& y_pred, const ContinuationOptions& options, Vector* y, int* iterations,
             double max_distance = INFINITY);

// The null vector of the held factorisation's [F_u F_lambda], oriented along its border, at the
// cost of one back-substitution.
bool NullVectorOfFactorisation(Workspace& ws, Vector* t);

// The unit tangent at a point y just corrected on the hyperplane with normal `border`, to
// about `tolerance` (from the held factorisation where that is cheaper than a fresh one:
// corrector.cc), oriented along `border`, the direction of travel. (A held factorisation's
// null vector comes oriented along that factorisation's own border, which may be an earlier
// point's: where the branch turned by more than a right angle since (at the minimum step,
// where the angle check is waived), it came out reversed, and each step went back over the
// last one (harmonic balance's branch of sigma = 0.4, zeta = 0.02 from omega = 1.2, deep in
// contact loss near 0.702, shuttled between two orbits 1e-8 apart until max_points, 50 s.)
// determinant_at_y: a factorisation at y itself, exact, whose determinant Orientation reads.
bool TangentAfterCorrection(const ContinuationProblem& problem, Workspace& ws, const Vector& y,
                            const Vector& border, Vector* t, double tolerance,
                            bool determinant_at_y = false);

// Tangent accuracies: at the branch's points, for the predictor, the step control and the
// folds' signs (the error is also kept below a thousandth of the lambda component): 1e-6
// moves a predictor by h 1e-6, far below what its corrector removes, and cost the benchmark
// curve 3 % fewer instructions than 1e-9 (the same folds, to the bit); in event location,
// below the folds' test-function tolerance (1e-12). (1e-5 would save another 0.9 %, but the
// points' tangents, which a caller may use, would then be good to 2e-5 only.)
constexpr double kPointTangentTolerance = 1e-6;
constexpr double kEventTangentTolerance = 1e-14;

// Unit tangent at y, oriented so that t . orientation > 0.
bool Tangent(const ContinuationProblem& problem, Workspace& ws, const Vector& y,
             const Vector& orientation, Vector* t);

// Radians between two unit vectors.
inline double AngleBetween(const Vector& a, const Vector& b) {
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}

// sign(t . w) from the held factorisation of [F_u F_lambda; b^T] (BranchPoint::orientation):
// det = b . w and t is parallel to w, so sign(t . w) = sign(det) sign(b . t). (The dense
// determinant's sign is the permutation's times the signs of U's diagonal: its magnitude would
// overflow.)
int Orientation(const Workspace& ws, const Vector& t, double* log_abs_det = nullptr);

// The problem's monitors at y = (u, lambda).
Vector MonitorsAt(const ContinuationProblem& problem, const Vector& y);

// A branch point at y = (u, lambda) with tangent t, its monitors evaluated.
BranchPoint MakePoint(const ContinuationProblem& problem, const Vector& y, const Vector& t,
                      int iterations);

// (u, lambda) as one vector.
inline Vector Stack(const Vector& u, double lambda) {
  Vector y(u.size() + 1);
  y << u, lambda;
  return y;
}

}  // namespace hertzcont::detail
