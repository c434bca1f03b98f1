#include "hertzcont/continuation/detail/corrector.h"

#include <algorithm>
#include <cmath>

namespace hertzcont::detail {

bool Evaluate(const ContinuationProblem& problem, Workspace& ws, const Vector& y) {
  ++ws.evaluations;
  ws.jacobian_factorised = false;
  const int n = ws.n;
  ws.u = y.head(n);  // a Vector: passing the block itself would copy it into a temporary
  return problem.Evaluate(ws.u, y[n], &ws.residual, &ws.jacobian, &ws.jacobian_lambda) &&
         AllFinite(ws.residual) && AllFinite(ws.jacobian_lambda);
}

namespace {

// Evaluates residual and Jacobian at y (unless the workspace already holds them there:
// `evaluated`) and factorises [F_u F_lambda; border^T] there.
bool Factorise(const ContinuationProblem& problem, Workspace& ws, const Vector& y,
               const Vector& border, bool evaluated = false, bool exact = false) {
  ws.factored = false;
  if (!evaluated && !Evaluate(problem, ws, y)) return false;
  ++ws.factorisations;
  const int coupled = exact ? -1 : problem.coupled_unknowns(y[ws.n]);
  if (!ws.lu.ComputeBordered(ws.jacobian, ws.jacobian_lambda, border, &ws.bordered,
                             coupled < ws.n ? coupled : -1)) {
    return false;
  }
  ws.factored = true;
  ws.jacobian_factorised = true;
  ws.border = border;
  ws.null_known = false;
  ws.drift = 0.0;
  ws.history = 0;
  return true;
}

// Solves [F_u F_lambda; t^T] x = rhs with the factorisation held, whose border may differ
// from t: with A = [F_u F_lambda] and z its null vector, x = x_b + alpha z solves A x = rhs_top
// for any alpha, and alpha fixes t . x = rhs_n. (A chord step from the last point's
// factorisation thus needs no refactorisation for the new tangent.)
bool SolveBordered(Workspace& ws, const Vector& t, const Vector& rhs, Vector* x) {
  ws.lu.solve(rhs, x);
  if (t.size() == ws.border.size() && t == ws.border) return true;
  if (!ws.null_known) {
    ws.unit.setZero();
    ws.unit[ws.n] = 1.0;
    ws.null_vector.resize(ws.n + 1);
    ws.lu.solve(ws.unit, &ws.null_vector);
    const double norm = ws.null_vector.norm();
    if (!std::isfinite(norm) || norm == 0.0) return false;
    ws.null_vector /= norm;
    ws.null_known = true;
  }
  const double along = t.dot(ws.null_vector);
  if (!(std::abs(along) > 1e-8)) return false;
  *x += ((rhs[ws.n] - t.dot(*x)) / along) * ws.null_vector;
  return AllFinite(*x);
}

// Broyden's good update in Deuflhard's error-oriented form (QNERR): with the held
// factorisation's correction v = -B0^-1 G(y_(k+1)) in ws.delta, each earlier step s_i folds
// in as v += (s_i . v / |s_i|^2) s_(i+1), and the step is v / (1 - s_k . v / |s_k|^2). The
// updates cost O(k n) and turn the chord's linear contraction superlinear. False when the
// update breaks down (1 - alpha near zero).
bool QuasiNewtonStep(Workspace& ws) {
  const int m = ws.history;
  for (int i = 0; i + 1 < m; ++i) {
    ws.delta += (ws.steps.col(i).dot(ws.delta) / ws.step_norms[i]) * ws.steps.col(i + 1);
  }
  const double alpha = ws.steps.col(m - 1).dot(ws.delta) / ws.step_norms[m - 1];
  if (!(std::abs(1.0 - alpha) > 1e-3)) return false;
  ws.delta /= 1.0 - alpha;
  return AllFinite(ws.delta);
}

void RememberStep(Workspace& ws) {
  if (ws.steps.cols() <= ws.history) {
    ws.steps.conservativeResize(Eigen::NoChange, 2 * ws.steps.cols());
    ws.step_norms.conservativeResize(ws.steps.cols());
  }
  const double norm = ws.delta.squaredNorm();
  if (!(norm > 0.0)) return;
  ws.steps.col(ws.history) = ws.delta;
  ws.step_norms[ws.history] = norm;
  ++ws.history;
}

}  // namespace

// Flattened: the compiler had left some of the corrector's Eigen reductions and assignments
// out of line (2.966 M instructions a benchmark curve against 2.942 M flattened).
[[gnu::flatten]] bool Correct(const ContinuationProblem& problem, Workspace& ws, const Vector& t,
                              const Vector& y_pred, const ContinuationOptions& options, Vector* y,
                              int* iterations, double max_distance) {
  // A quasi-Newton step costs a residual and a back-substitution; four of them weigh about
  // one Newton iteration for the step controller (two let it cut the benchmark curve's steps
  // to 38 points from 28 and cost 40 % more time).
  constexpr int kChordsPerIteration = 4;
  const int n = ws.n;
  const bool chord = options.chord_contraction > 0.0 && problem.CheapResidual();
  *y = y_pred;
  const double tolerance = NewtonTolerance(problem, options, y_pred.head(n));
  NewtonMonitor monitor{tolerance};
  bool refactor = !chord || !ws.factored;
  if (!refactor) ws.drift = INFINITY;  // held from another corrector: not at this path
  ws.history = 0;                      // and its updates were along another path
  int factorisations = 0, chords = 0;
  bool restarted = false;
  // The iteration budget is in Newton-iteration equivalents, chord steps at their weight.
  const auto work = [&] { return kChordsPerIteration * factorisations + chords; };
  while (work() < kChordsPerIteration * options.max_newton_iterations) {
    const bool refactor_done = refactor;
    if (refactor) {
      if (!Factorise(problem, ws, *y, t)) return false;
      // A chord step can understate the remaining error (an old Jacobian that is too stiff):
      // Newton's contraction is judged afresh, or its first step would look like divergence.
      if (chords > 0) monitor = NewtonMonitor{tolerance};
      ++factorisations;
    } else {
      ++ws.evaluations;
      ws.u = y->head(n);
      if (!problem.Evaluate(ws.u, (*y)[n], &ws.residual, nullptr, nullptr) ||
          !AllFinite(ws.residual)) {
        return false;
      }
      ++chords;
    }
    ws.rhs.head(n) = -ws.residual;
    ws.rhs[n] = -t.dot(*y - y_pred);
    if (!SolveBordered(ws, t, ws.rhs, &ws.delta)) {
      if (refactor) return false;
      refactor = true;  // the held factorisation's null vector is nearly orthogonal to t
      continue;
    }
    const bool updated = refactor || ws.history == 0 || QuasiNewtonStep(ws);
    const double step = ws.delta.lpNorm<Eigen::Infinity>();
    if (!refactor) {
      const double theta = step / monitor.previous;
      // Steps that do not contract may already have led away (the first one from a held
      // factorisation cannot be judged): Newton starts afresh from the predictor.
      // A second failure goes on from where Newton's restart got to: restarting again would
      // repeat the same steps to the same failure (the benchmark curve spent 10 evaluations
      // so past its upper fold, until the budget ran out).
      if (!updated || !std::isfinite(step) || (monitor.iteration > 0 && theta >= 1.0)) {
        if (!restarted) {
          *y = y_pred;
          monitor = NewtonMonitor{tolerance};
          restarted = true;
        }
        refactor = true;
        continue;
      }
      refactor = monitor.iteration > 0 && theta > options.chord_contraction;
    } else {
      refactor = !chord;
    }
    if (chord) RememberStep(ws);
    *y += ws.delta;
    // With chord steps even Newton's last step counts: declared convergence (from the
    // contraction) can follow a step of 1e-5, and the tangent from the factorisation before
    // it is that far off. Newton's corrector (expensive residuals: shooting) keeps that
    // tangent, which saves an evaluation with its Jacobian per point.
    ws.drift = refactor_done ? (chord ? step : 0.0) : ws.drift + step;
    *iterations = factorisations + (chords + kChordsPerIteration - 1) / kChordsPerIteration;
    if (max_distance < INFINITY && (*y - y_pred).norm() > max_distance) return false;
    switch (monitor.Update(step)) {
      case NewtonMonitor::kConverged:
        return true;
      case NewtonMonitor::kDiverged:
        return false;
      case NewtonMonitor::kContinue:
        break;
    }
  }
  return false;
}

bool NullVectorOfFactorisation(Workspace& ws, Vector* t) {
  ws.rhs.setZero();
  ws.rhs[ws.n] = 1.0;
  t->resize(ws.n + 1);
  ws.lu.solve(ws.rhs, t);
  const double norm = t->norm();
  if (!std::isfinite(norm) || norm == 0.0) return false;
  *t /= norm;
  ws.null_vector = *t;
  ws.null_known = true;
  return true;
}

namespace {

// y = [A c] x (A n x n, c of n, x of n + 1).
void BorderedProduct(const Matrix& a, const Vector& c, const double* x, double* y) {
  const Eigen::Index n = a.rows();
  for (Eigen::Index i = 0; i < n; ++i) y[i] = c[i] * x[n];
  AddProduct(a, x, 1.0, y);
}

// The null vector of [F_u F_lambda] at y from the held factorisation, made at a nearby iterate
// y': its null vector refined with the Jacobian at y (evaluated, not factorised). The
// refinement t -= B'^-1 [A(y) t; 0] keeps border . t and contracts by about
// |B'^-1 (A(y) - A(y'))| (0.01-0.05 per step when y' lies within a corrector's last steps of
// y, 0.12 from the last point's factorisation on the benchmark curve); one that does not
// contract fast returns false, and the caller factorises at y (with the Jacobian evaluated
// here, when *evaluated). It stops once a correction is below `tolerance` and a thousandth of
// the tangent's lambda component (whose sign marks folds), or at the rounding floor of
// A(y) t, where a factorisation at y leaves its tangent. A decoupled factorisation at y itself
// (jacobian_at_y: the workspace holds A(y) already) is refined the same way, by about the
// coupling it dropped per step.
bool RefinedNullVector(const ContinuationProblem& problem, Workspace& ws, const Vector& y,
                       double tolerance, Vector* t, bool* evaluated, bool jacobian_at_y = false) {
  // Contraction demanded of each step, and the largest step still taken as rounding noise
  // once the contraction stalls (a tangent from a factorisation is good to about cond eps).
  constexpr double kContraction = 0.25, kFloor = 1e-11;
  *evaluated = false;
  if (!NullVectorOfFactorisation(ws, t)) return false;
  if (!jacobian_at_y && !Evaluate(problem, ws, y)) return false;
  *evaluated = true;
  const int n = ws.n;
  double previous = INFINITY;
  for (int k = 0; k < 10; ++k) {
    BorderedProduct(ws.jacobian, ws.jacobian_lambda, t->data(), ws.rhs.data());
    ws.rhs[n] = 0.0;
    ws.lu.solve(ws.rhs, &ws.delta);
    const double step = ws.delta.lpNorm<Eigen::Infinity>();
    if (!std::isfinite(step)) return false;
    const double theta = k == 0 ? 0.0 : step / previous;
    if (theta > kContraction && step > kFloor) return false;
    *t -= ws.delta;
    const double wanted = std::min(tolerance, 1e-3 * std::abs((*t)[n]));
    // The last correction itself below the tolerance (the error after it is theta times
    // smaller): the contraction's estimate alone was 4x optimistic where theta grew.
    if (step <= wanted || theta > kContraction) {
      t->normalize();
      return true;
    }
    previous = step;
  }
  return false;
}

// The tangent at a point y just corrected on the hyperplane with normal `border`, to about
// `tolerance`: the held factorisation's null vector when the iterate has moved less than that
// from where it was made; else that null vector refined at y, where that is cheaper than a
// factorisation (many unknowns, or a short drift: the refinement then contracts fast; not a
// decoupled factorisation from far off, which contracts slowly);
// else a fresh factorisation at y. The orientation then reads the held factorisation's
// determinant, whose sign changes only at a branch point between the two; a branch point's
// location, which reads its magnitude, asks for a factorisation at y (determinant_at_y), and
// an exact one. A decoupled factorisation's null vector is always refined.
bool UnorientedTangentAfterCorrection(const ContinuationProblem& problem, Workspace& ws,
                                      const Vector& y, const Vector& border, Vector* t,
                                      double tolerance, bool determinant_at_y) {
  // From 30 unknowns the refinement (5-8 steps from the last point's factorisation) is cheaper
  // than the factorisation it saves; at 14 it costs more, unless the drift is short (a step
  // or two). Measured interleaved (docs/performance.md): the paper's rig curve with contact
  // loss (H up to 128) 18 % faster; the benchmark curve (H <= 19) 53 factorisations instead
  // of 62, the same time within noise.
  constexpr int kRefineFrom = 29;
  constexpr double kShortDrift = 1e-4;
  // A decoupled factorisation held from further than this (the corrector's first step, made at
  // the predictor) refines by about 0.17 a step at a drift of 1e-2: seven steps to the
  // points' 1e-6. Decoupled again at y, a factorisation costs less than the four steps it
  // saves (its own refinement contracts by 0.003-0.03). -2.5 % instructions on the benchmark
  // curve, -1.2 % on eighteen others, the same folds to 13 digits (docs/performance.md).
  constexpr double kLongDrift = 3e-3;
  // The held factorisation's null vector as it is, when its error (about the drift) also
  // stays below a thousandth of its lambda component, whose sign marks folds.
  const bool approximate = ws.factored && ws.lu.approximate();
  if (!approximate && ws.factored && ws.drift <= tolerance && NullVectorOfFactorisation(ws, t) &&
      ws.drift <= 1e-3 * std::abs((*t)[ws.n])) {
    return true;
  }
  bool evaluated = false;
  // A decoupled factorisation made within the tolerance of y, whose Jacobian the workspace
  // still holds (a carried point's, corrected by a step of ~1e-9): its own null vector,
  // refined with that Jacobian, is y's to about the drift, as an exact one's is above. (Not
  // where the determinant is read: that asks for an exact factorisation at y.)
  if (!determinant_at_y && approximate && ws.jacobian_factorised && ws.drift <= tolerance &&
      RefinedNullVector(problem, ws, y, tolerance, t, &evaluated, /*jacobian_at_y=*/true) &&
      ws.drift <= 1e-3 * std::abs((*t)[ws.n])) {
    return true;
  }
  evaluated = false;
  if (!determinant_at_y && ws.factored && !(approximate && ws.drift > kLongDrift) &&
      (approximate || ws.n >= kRefineFrom || ws.drift <= kShortDrift) &&
      RefinedNullVector(problem, ws, y, tolerance, t, &evaluated)) {
    return true;
  }
  if (!Factorise(problem, ws, y, border, evaluated, /*exact=*/determinant_at_y)) return false;
  if (!ws.lu.approximate()) return NullVectorOfFactorisation(ws, t);
  return RefinedNullVector(problem, ws, y, tolerance, t, &evaluated, /*jacobian_at_y=*/true);
}

}  // namespace

bool TangentAfterCorrection(const ContinuationProblem& problem, Workspace& ws, const Vector& y,
                            const Vector& border, Vector* t, double tolerance,
                            bool determinant_at_y) {
  if (!UnorientedTangentAfterCorrection(problem, ws, y, border, t, tolerance, determinant_at_y)) {
    return false;
  }
  if (t->dot(border) < 0.0) *t = -*t;
  return true;
}

bool Tangent(const ContinuationProblem& problem, Workspace& ws, const Vector& y,
             const Vector& orientation, Vector* t) {
  if (!Factorise(problem, ws, y, orientation)) return false;
  if (!ws.lu.approximate()) return NullVectorOfFactorisation(ws, t);
  bool evaluated = false;
  return RefinedNullVector(problem, ws, y, kEventTangentTolerance, t, &evaluated,
                           /*jacobian_at_y=*/true);
}

int Orientation(const Workspace& ws, const Vector& t, double* log_abs_det) {
  double log_sum = 0.0;
  // The logarithms only when asked for: at every point they had cost 1.5 % of a curve's time.
  const int sign = ws.lu.Sign(log_abs_det != nullptr ? &log_sum : nullptr);
  if (sign == 0) return 0;
  const double along = ws.border.dot(t);
  // |det| with the border's component along t divided out: |t . w| itself.
  if (log_abs_det != nullptr) *log_abs_det = log_sum - std::log(std::abs(along));
  return along > 0.0 ? sign : along < 0.0 ? -sign : 0;
}

Vector MonitorsAt(const ContinuationProblem& problem, const Vector& y) {
  Vector values;
  const int n = static_cast<int>(y.size()) - 1;
  problem.Monitors(y.head(n), y[n], &values);
  return values;
}

BranchPoint MakePoint(const ContinuationProblem& problem, const Vector& y, const Vector& t,
                      int iterations) {
  const int n = static_cast<int>(y.size()) - 1;
  BranchPoint point{y.head(n), y[n], t, Vector(), iterations, 0, problem.discretisation()};
  problem.Monitors(point.u, point.lambda, &point.monitors);  // u itself: no copy of y's head
  return point;
}

}  // namespace hertzcont::detail
