#include "hertzcont/continuation/continue.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <stdexcept>

#include "hertzcont/core/bordered_lu.h"
#include "hertzcont/core/check.h"
#include "hertzcont/core/find_root.h"

namespace hertzcont {
namespace {

const char* TerminationName(ContinuationTermination t) {
  switch (t) {
    case ContinuationTermination::kNotCalled: return "not called";
    case ContinuationTermination::kReachedBoundary: return "reached the parameter bound";
    case ContinuationTermination::kMaxPoints: return "max points reached";
    case ContinuationTermination::kStepTooSmall: return "step too small";
    case ContinuationTermination::kInitialPointFailed: return "initial point did not converge";
    case ContinuationTermination::kFoldsFound: return "found the requested folds";
    case ContinuationTermination::kStalled: return "stalled";
    case ContinuationTermination::kObserverStopped:
      return "stopped by its observer";
  }
  return "?";
}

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
double NewtonTolerance(const ContinuationProblem& problem, const ContinuationOptions& options,
                       const Eigen::Ref<const Vector>& u) {
  return options.newton_tolerance * std::max(1.0, problem.ToleranceScale(u));
}

// A non-finite Jacobian needs no O(n^2) check here: it makes the Newton step (or the tangent)
// non-finite, which the corrector treats as divergence.
bool Evaluate(const ContinuationProblem& problem, Workspace& ws, const Vector& y) {
  ++ws.evaluations;
  ws.jacobian_factorised = false;
  const int n = ws.n;
  ws.u = y.head(n);  // a Vector: passing the block itself would copy it into a temporary
  return problem.Evaluate(ws.u, y[n], &ws.residual, &ws.jacobian, &ws.jacobian_lambda) &&
         AllFinite(ws.residual) && AllFinite(ws.jacobian_lambda);
}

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

// Newton on {F(y) = 0, t . (y - y_pred) = 0} from y = y_pred. For problems whose residual is
// cheap next to a factorisation (ContinuationProblem::CheapResidual), quasi-Newton steps keep
// the factorisation held (the last point's, or this corrector's), with Broyden's updates, while
// each contracts by options.chord_contraction or better; a slower one brings a fresh
// factorisation. *iterations counts factorisations plus a quarter of the quasi-Newton steps
// (the step controller's measure of the corrector's work).
// An iterate further than max_distance from the predictor ends the corrector as failed.
// Flattened: the compiler had left some of the corrector's Eigen reductions and assignments
// out of line (2.966 M instructions a benchmark curve against 2.942 M flattened).
[[gnu::flatten]] bool Correct(const ContinuationProblem& problem, Workspace& ws, const Vector& t,
                              const Vector& y_pred, const ContinuationOptions& options, Vector* y,
                              int* iterations, double max_distance = INFINITY) {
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
  ws.history = 0;  // and its updates were along another path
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
      case NewtonMonitor::kConverged: return true;
      case NewtonMonitor::kDiverged: return false;
      case NewtonMonitor::kContinue: break;
    }
  }
  return false;
}

// The null vector of the held factorisation's [F_u F_lambda], oriented along its border, at the
// cost of one back-substitution.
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
// factorisation (many unknowns, or a short drift: the refinement then contracts fast);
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
  if (!determinant_at_y && ws.factored &&
      (approximate || ws.n >= kRefineFrom || ws.drift <= kShortDrift) &&
      RefinedNullVector(problem, ws, y, tolerance, t, &evaluated)) {
    return true;
  }
  if (!Factorise(problem, ws, y, border, evaluated, /*exact=*/determinant_at_y)) return false;
  if (!ws.lu.approximate()) return NullVectorOfFactorisation(ws, t);
  return RefinedNullVector(problem, ws, y, tolerance, t, &evaluated, /*jacobian_at_y=*/true);
}

// The same, oriented along `border` (the direction of travel). A held factorisation's null
// vector comes oriented along that factorisation's own border, which may be an earlier
// point's: where the branch turned by more than a right angle since (at the minimum step,
// where the angle check is waived), it came out reversed, and each step went back over the
// last one (harmonic balance's branch of sigma = 0.4, zeta = 0.02 from omega = 1.2, deep in
// contact loss near 0.702, shuttled between two orbits 1e-8 apart until max_points, 50 s).
bool TangentAfterCorrection(const ContinuationProblem& problem, Workspace& ws, const Vector& y,
                            const Vector& border, Vector* t, double tolerance,
                            bool determinant_at_y = false) {
  if (!UnorientedTangentAfterCorrection(problem, ws, y, border, t, tolerance, determinant_at_y)) {
    return false;
  }
  if (t->dot(border) < 0.0) *t = -*t;
  return true;
}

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
             const Vector& orientation, Vector* t) {
  if (!Factorise(problem, ws, y, orientation)) return false;
  if (!ws.lu.approximate()) return NullVectorOfFactorisation(ws, t);
  bool evaluated = false;
  return RefinedNullVector(problem, ws, y, kEventTangentTolerance, t, &evaluated,
                           /*jacobian_at_y=*/true);
}

// Radians between two unit vectors.
double AngleBetween(const Vector& a, const Vector& b) {
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}

// sign(t . w) from the held factorisation of [F_u F_lambda; b^T] (BranchPoint::orientation):
// det = b . w and t is parallel to w, so sign(t . w) = sign(det) sign(b . t). (The dense
// determinant's sign is the permutation's times the signs of U's diagonal: its magnitude would
// overflow.)
int Orientation(const Workspace& ws, const Vector& t, double* log_abs_det = nullptr) {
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

Vector Stack(const Vector& u, double lambda) {
  Vector y(u.size() + 1);
  y << u, lambda;
  return y;
}

// The branch between point a (with tangent ta) and arclength h is parametrised by s: the
// corrector on the hyperplane through y_a + s t_a orthogonal to t_a.
struct Segment {
  const ContinuationProblem& problem;
  Workspace& ws;
  const ContinuationOptions& options;
  Vector ya, ta;
  // The far end, when known: the predictor is then the cubic Hermite interpolant through
  // both ends (points and tangents), much closer to the branch than the tangent line, so
  // each corrector in event location needs fewer iterations. Its offset along ta is a
  // monotone reparametrisation of s that keeps both ends.
  const Vector* yb = nullptr;
  const Vector* tb = nullptr;
  double s_end = 0.0;

  Vector Predictor(double s) const {
    if (yb == nullptr || s_end <= 0.0) return ya + s * ta;
    const double x = s / s_end, x2 = x * x, x3 = x2 * x;
    return (2 * x3 - 3 * x2 + 1) * ya + (x3 - 2 * x2 + x) * s_end * ta +
           (-2 * x3 + 3 * x2) * (*yb) + (x3 - x2) * s_end * (*tb);
  }
  // Its component i alone (the boundary's bisection asks for lambda sixty times).
  double PredictorAt(double s, Eigen::Index i) const {
    if (yb == nullptr || s_end <= 0.0) return ya[i] + s * ta[i];
    const double x = s / s_end, x2 = x * x, x3 = x2 * x;
    return (2 * x3 - 3 * x2 + 1) * ya[i] + (x3 - 2 * x2 + x) * s_end * ta[i] +
           (-2 * x3 + 3 * x2) * (*yb)[i] + (x3 - x2) * s_end * (*tb)[i];
  }

  // dy/ds = Speed(s, t) t at the corrected point y(s) with tangent t: y(s) lies on the
  // hyperplane ta . (y - Predictor(s)) = 0, so ta . y'(s) = d/ds (ta . Predictor(s)).
  double Speed(double s, const Vector& t) const {
    double advance = 1.0;  // the tangent line's
    if (yb != nullptr && s_end > 0.0) {
      const double x = s / s_end, x2 = x * x;
      advance = ((6 * x2 - 6 * x) * ta.dot(ya) + (-6 * x2 + 6 * x) * ta.dot(*yb)) / s_end +
                (3 * x2 - 4 * x + 1) + (3 * x2 - 2 * x) * ta.dot(*tb);
    }
    return advance / ta.dot(t);
  }

  // Where the interpolant's lambda component (the last) is stationary, in (0, s_end), or NaN:
  // a fold's first estimate. The linear interpolation of the ends' tangents reads only their
  // lambda components; this also reads how far lambda moved between the ends.
  double StationaryLambda() const {
    if (yb == nullptr || s_end <= 0.0) return NAN;
    const Eigen::Index l = ya.size() - 1;
    // s_end dP_l/ds = 6 x (1 - x) (lb - la) + s_end ((3x^2 - 4x + 1) ta_l + (3x^2 - 2x) tb_l).
    const double rise = (*yb)[l] - ya[l], p = s_end * ta[l], q = s_end * (*tb)[l];
    const double c2 = -6.0 * rise + 3.0 * p + 3.0 * q, c1 = 6.0 * rise - 4.0 * p - 2.0 * q, c0 = p;
    const double discriminant = c1 * c1 - 4.0 * c2 * c0;
    if (!(discriminant >= 0.0)) return NAN;
    // The root in (0, 1), computed without cancellation.
    const double w = -0.5 * (c1 + std::copysign(std::sqrt(discriminant), c1));
    for (const double x : {w / c2, c0 / w}) {
      if (x > 0.0 && x < 1.0) return x * s_end;
    }
    return NAN;
  }

  // The corrected point at s, into *y (and its tangent into *t). With t_near, *y holds a
  // corrected point nearby and t_near its tangent: where residuals are exact to rounding
  // (harmonic balance), Newton then starts from that tangent line's crossing of the
  // hyperplane, far closer to the branch than the interpolant once a search has closed in (the
  // benchmark curve's fold searches: the interpolant 4.8e-4 off at every estimate). Shooting's
  // tangents carry the integrator's noise, and its impacting fold went unlocated from them.
  bool At(double s, Vector* y, Vector* t, int* orientation = nullptr, double* log_abs_det = nullptr,
          const Vector* t_near = nullptr) const {
    int iterations = 0;
    Vector pred = Predictor(s);
    if (t_near != nullptr && problem.CheapResidual()) {
      // The hyperplane is ta . (y - Predictor(s)) = 0; the line y_near + a t_near crosses it at
      // a = ta . (Predictor(s) - y_near) / (ta . t_near).
      const double along = ta.dot(*t_near);
      if (std::abs(along) > 1e-3) pred = *y + (ta.dot(pred - *y) / along) * *t_near;
    }
    if (!Correct(problem, ws, ta, pred, options, y, &iterations)) return false;
    if (t == nullptr) return true;
    if (!TangentAfterCorrection(problem, ws, *y, ta, t, kEventTangentTolerance,
                                log_abs_det != nullptr)) {
      return false;
    }
    if (orientation != nullptr) *orientation = Orientation(ws, *t, log_abs_det);
    return true;
  }
};

EventType TypeOf(MonitorKind kind) {
  switch (kind) {
    case MonitorKind::kGrazing: return EventType::kGrazing;
    case MonitorKind::kStability: return EventType::kStabilityChange;
    case MonitorKind::kPeriodDoubling: return EventType::kPeriodDoubling;
    case MonitorKind::kOther: return EventType::kOther;
  }
  return EventType::kOther;
}

// A branch point between the segment's ends, where the orientation changes sign from
// sign_a. Bisection on that sign; close to the branch point the hyperplane also cuts the
// crossing branch, so correctors there may fail, the closer the likelier. t . w is smooth
// with a simple root there, so the last three corrections (both sides among them) give it by
// inverse quadratic interpolation, third-order accurate, however far the bisection got.
// Located: bisected to the tolerance, or interpolated from a bracket below 1e-4 of the
// segment (the interpolation's error is then of the order of the bracket cubed).
bool LocateBranchPoint(const ContinuationProblem& problem, const Segment& segment,
                       const ContinuationOptions& options, double h, double sign_a,
                       BranchPoint* point, double* root, double* bracket) {
  struct Sample {
    double s, value;  // value: t . w relative to the first correction's
    Vector y, t;
  };
  std::vector<Sample> samples;
  double lo = 0.0, hi = h, log_reference = NAN;
  while (hi - lo > options.event_tolerance) {
    const double mid = 0.5 * (lo + hi);
    Vector y, t;
    int sign = 0;
    double log_abs_det = 0.0;
    if (!segment.At(mid, &y, &t, &sign, &log_abs_det) || sign == 0) break;
    if (std::isnan(log_reference)) log_reference = log_abs_det;
    (sign == sign_a ? lo : hi) = mid;
    samples.push_back({mid, sign * std::exp(log_abs_det - log_reference), y, t});
  }
  *bracket = hi - lo;
  *root = 0.5 * (lo + hi);
  const size_t k = samples.size();
  const bool both_sides = std::any_of(samples.begin(), samples.end(), [&](const Sample& x) {
    return (x.value > 0.0) != (samples.back().value > 0.0);
  });
  if (k >= 3 && both_sides) {
    const Sample* p[3] = {&samples[k - 3], &samples[k - 2], &samples[k - 1]};
    double root_s = 0.0;
    for (int i = 0; i < 3; ++i) {
      double w = 1.0;
      for (int j = 0; j < 3; ++j) {
        if (j != i) w *= -p[j]->value / (p[i]->value - p[j]->value);
      }
      root_s += w * p[i]->s;
    }
    if (root_s >= lo && root_s <= hi) *root = root_s;
    // The state there: Lagrange interpolation in s through the same three points.
    Vector y = Vector::Zero(p[0]->y.size()), t = Vector::Zero(p[0]->t.size());
    for (int i = 0; i < 3; ++i) {
      double w = 1.0;
      for (int j = 0; j < 3; ++j) {
        if (j != i) w *= (*root - p[j]->s) / (p[i]->s - p[j]->s);
      }
      y += w * p[i]->y;
      t += w * p[i]->t;
    }
    *point = MakePoint(problem, y, t.normalized(), 0);
  } else if (k >= 1) {
    *root = samples.back().s;
    *point = MakePoint(problem, samples.back().y, samples.back().t, 0);
  }
  return *bracket <= options.event_tolerance || (k >= 3 && both_sides && *bracket <= 1e-4 * h);
}

// Sign changes between points a and b of the tangent's lambda component (folds: -1) and of
// each monitor (its index), with the values at both ends. The values are those of the points'
// own discretisations, which need not be the same.
std::vector<std::pair<int, std::pair<double, double>>> SignChanges(
    const ContinuationOptions& options, const BranchPoint& a, const BranchPoint& b) {
  std::vector<std::pair<int, std::pair<double, double>>> changes;
  const double a_lambda = a.tangent[a.tangent.size() - 1];
  const double b_lambda = b.tangent[b.tangent.size() - 1];
  if (options.locate_folds && a_lambda * b_lambda < 0.0) changes.push_back({-1, {a_lambda, b_lambda}});
  if (options.locate_branch_points && a.orientation * b.orientation < 0) {
    changes.push_back({-2, {a.orientation, b.orientation}});
  }
  for (int i = 0; i < a.monitors.size() && i < b.monitors.size(); ++i) {
    if (a.monitors[i] * b.monitors[i] < 0.0) changes.push_back({i, {a.monitors[i], b.monitors[i]}});
  }
  return changes;
}

// Locates the sign changes of the tangent's lambda component (folds) and of each monitor
// between points a and b (b at arclength h from a along ta), both on the current
// discretisation. `roots` holds, for each sign change (its `which`), where along the segment
// its event was found: as it comes in, those of an earlier pass over the same segment on a
// coarser discretisation, where each search starts; as it goes out, this pass's.
void LocateEvents(const ContinuationProblem& problem, Workspace& ws,
                  const ContinuationOptions& options, const BranchPoint& a, const BranchPoint& b,
                  double h, int index, std::vector<Event>* events,
                  std::vector<std::pair<int, double>>* roots) {
  const std::vector<std::pair<int, double>> earlier = std::move(*roots);
  roots->clear();
  const Vector yb = Stack(b.u, b.lambda);
  const Segment segment{problem, ws, options, Stack(a.u, a.lambda), a.tangent, &yb, &b.tangent, h};
  const int n = static_cast<int>(a.u.size());
  for (const auto& [which, values] : SignChanges(options, a, b)) {
    Vector y, t;
    double last_s = NAN;  // the root is usually the last point evaluated: no re-correction
    Vector t_before;      // the tangent at the estimate before that, at before_s
    double before_s = NAN;
    // If the location fails (a corrector inside the segment stalls on a noisy residual), the
    // event is reported, unlocated, at the corrected point where the test function was
    // smallest, the segment's ends included: a fold's end point often lies close to it.
    // (Only its state is kept on the way: a point's monitors can cost an integration.)
    BranchPoint best = std::abs(values.first) <= std::abs(values.second) ? a : b;
    double best_value = std::min(std::abs(values.first), std::abs(values.second));
    Vector best_y, best_t;
    int orientation = 0, best_orientation = 0;
    const auto g = [&](double s, double* value) {
      before_s = last_s;
      t_before.swap(t);  // t is overwritten next (two buffers, swapped: no allocation)
      last_s = NAN;
      if (!segment.At(
              s, &y, &t, &orientation, nullptr,
              std::isfinite(before_s) && t_before.size() == y.size() ? &t_before : nullptr)) {
        return false;
      }
      last_s = s;
      *value = which == -1 ? t[n] : MonitorsAt(problem, y)[which];
      if (std::abs(*value) < best_value) {
        best_value = std::abs(*value);
        best_y = y;
        best_t = t;
        best_orientation = orientation;
      }
      return true;
    };
    // A fold's last secant step is often far shorter than the one before it (the secant
    // converges superlinearly): the point there is then the latest corrected point moved
    // along its tangent by step x dy/ds, off the branch by about curvature x speed x step^2 / 2,
    // and the tangent is extrapolated linearly from the latest two, off by about
    // curvature^2 x step x the step before. Both must lie far below what a corrector there
    // would leave. That saves each of the benchmark curve's folds its last corrector.
    // (Measured against fresh null vectors: 1.7e-14 off, docs/performance.md.)
    const auto may_extrapolate = [&](double s, double s_last, double s_older) {
      if (which != -1 || s_last != last_s || s_older != before_s) return false;
      const double step = std::abs(s - s_last), previous = std::abs(s_last - s_older);
      // |dt/ds| and |dy/ds| in the segment's parameter s (not the arclength).
      const double curvature = (t - t_before).norm() / previous;
      const double speed = std::abs(segment.Speed(s_last, t));
      return step <= 1e-2 * previous &&
             0.5 * curvature * speed * step * step <= 1e-3 * options.newton_tolerance &&
             curvature * curvature * step * previous <= options.fold_tangent_tolerance;
    };
    double root = 0.5 * h, bracket = h;
    // At a fold lambda is stationary: lambda(s) - lambda_fold ~ t_lambda^2 / (2 lambda''), so a
    // tangent component below fold_tangent_tolerance pins lambda far below it.
    const double value_tolerance = which == -1 ? options.fold_tangent_tolerance : 0.0;
    bool found = false, extrapolated = false;
    if (which == -2) {
      found = LocateBranchPoint(problem, segment, options, h, values.first, &best, &root, &bracket);
    } else {
      double first_estimate = which == -1 ? segment.StationaryLambda() : NAN;
      for (const auto& [earlier_which, s] : earlier) {
        if (earlier_which == which) first_estimate = s;
      }
      found = FindRoot(g, 0.0, values.first, h, values.second, options.event_tolerance, &root,
                       &bracket, value_tolerance, may_extrapolate, &extrapolated, first_estimate);
      if (found) roots->push_back({which, root});
    }
    Event event;
    event.type = which == -1   ? EventType::kFold
                 : which == -2 ? EventType::kBranchPoint
                               : TypeOf(problem.monitor_kind(which));
    event.monitor = which;
    event.after_point = index;
    event.located = found;
    event.bracket = bracket;
    if (which == -2) {
      event.point = best;  // interpolated: a corrector there would be the likeliest to fail
    } else if (found && extrapolated) {
      const double step = root - last_s;
      const Vector dt_ds = (t - t_before) / (last_s - before_s);
      y += step * segment.Speed(last_s, t) * t;
      t += step * dt_ds;
      t.normalize();
      event.point = MakePoint(problem, y, t, 0);
      event.point.orientation = orientation;  // no branch point between the two
    } else if (found && (root == last_s || segment.At(root, &y, &t, &orientation))) {
      event.point = MakePoint(problem, y, t, 0);
      event.point.orientation = orientation;
      if (which == -1) event.located = event.located || std::abs(t[n]) <= options.fold_tangent_tolerance;
    } else {
      event.located = false;
      if (best_y.size() > 0) {
        best = MakePoint(problem, best_y, best_t, 0);
        best.orientation = best_orientation;
      }
      event.point = best;
    }
    events->push_back(std::move(event));
  }
}

// The step along t whose change of lambda is at most options.max_lambda_step.
double LambdaLimitedStep(const ContinuationOptions& options, const Vector& t, double h) {
  const double along = std::abs(t[t.size() - 1]);
  if (!(along * h > options.max_lambda_step)) return h;
  return std::max(options.max_lambda_step / along, options.min_step);
}

// A step that holds two sign changes of a monitor shows none at its ends: a narrow
// period-doubling tongue (0.055 wide near omega = 2) or a brief contact loss went unseen
// between two points of an unguided run. So where a monitor heads for zero, the next step
// goes no further than its linear extrapolation's zero: it then lands past a single crossing
// (which event location finds) or nearer a dip, whose two crossings it then sees unless they
// lie closer together than the shortened steps.
double MonitorGuardedStep(const ContinuationOptions& options,
                          const std::vector<BranchPoint>& points, double h_used, double h) {
  if (!options.guard_monitors || points.size() < 2) return h;
  const Vector& now = points.back().monitors;
  const Vector& before = points[points.size() - 2].monitors;
  if (now.size() != before.size()) return h;
  for (int i = 0; i < now.size(); ++i) {
    const double a = std::abs(before[i]), b = std::abs(now[i]);
    if (!std::isfinite(a) || !std::isfinite(b) || before[i] * now[i] <= 0.0 || b >= a) continue;
    // At most a fourfold cut per point: a monitor that hovers near zero (a multiplier's
    // modulus near 1 along an impacting branch, a branch born at the zero) must not pin the
    // step to min_step.
    const double to_zero = b / (a - b) * h_used;
    h = std::min(h, std::max({to_zero, 0.25 * h, options.min_step}));
  }
  return h;
}

}  // namespace

bool ContinuationOptions::IsValid(std::string* why) const {
  return CheckField(initial_step > 0.0, "initial_step", initial_step, "be > 0", why) &&
         CheckField(min_step > 0.0 && min_step <= initial_step, "min_step", min_step,
                    "lie in (0, initial_step]", why) &&
         CheckField(max_step >= initial_step, "max_step", max_step, "be >= initial_step", why) &&
         CheckField(lambda_min < lambda_max, "lambda_min", lambda_min, "be < lambda_max", why) &&
         CheckField(direction == 1 || direction == -1, "direction", direction, "be +1 or -1",
                    why) &&
         CheckField(max_points >= 2, "max_points", max_points, "be >= 2", why) &&
         CheckField(max_newton_iterations >= 2, "max_newton_iterations", max_newton_iterations,
                    "be >= 2", why) &&
         CheckField(newton_tolerance > 0.0 && newton_tolerance < 1e-2, "newton_tolerance",
                    newton_tolerance, "lie in (0, 1e-2)", why) &&
         CheckField(target_newton_iterations >= 1, "target_newton_iterations",
                    target_newton_iterations, "be >= 1", why) &&
         CheckField(max_tangent_angle > 0.0 && max_tangent_angle < 1.5, "max_tangent_angle",
                    max_tangent_angle, "lie in (0, 1.5) rad", why) &&
         CheckField(max_corrector_distance > 0.0, "max_corrector_distance", max_corrector_distance,
                    "be > 0", why) &&
         CheckField(max_step_growth > 1.0, "max_step_growth", max_step_growth, "be > 1", why) &&
         CheckField(max_lambda_step > 0.0, "max_lambda_step", max_lambda_step, "be > 0", why) &&
         CheckField(chord_contraction >= 0.0 && chord_contraction < 1.0, "chord_contraction",
                    chord_contraction, "lie in [0, 1)", why) &&
         CheckField(stall_points >= 0, "stall_points", stall_points, "be >= 0", why) &&
         CheckField(event_tolerance > 0.0, "event_tolerance", event_tolerance, "be > 0", why) &&
         CheckField(fold_tangent_tolerance >= 0.0 && fold_tangent_tolerance < 1e-3,
                    "fold_tangent_tolerance", fold_tangent_tolerance, "lie in [0, 1e-3)", why) &&
         CheckField(stop_after_folds >= 0, "stop_after_folds", stop_after_folds, "be >= 0", why) &&
         CheckField(sparse_above >= 0, "sparse_above", sparse_above, "be >= 0", why) &&
         CheckField(sparse_density > 0.0 && sparse_density <= 1.0, "sparse_density",
                    sparse_density, "lie in (0, 1]", why);
}

std::string ContinuationSummary::BriefReport() const {
  return std::string("continuation: ") + TerminationName(termination) + ", " +
         std::to_string(points) + " points, " + std::to_string(rejected_steps) +
         " rejected steps, " + std::to_string(newton_iterations) + " Newton iterations, " +
         std::to_string(evaluations) + " evaluations, " +
         std::to_string(factorisations) + " factorisations, " + std::to_string(adaptations) +
         " adaptations, " + FormatValue(seconds) + " s" + (message.empty() ? "" : ": " + message);
}

bool SolveAtFixedLambda(const ContinuationProblem& problem, double lambda, Vector* u,
                        const ContinuationOptions& options, int* iterations) {
  const int n = problem.num_unknowns();
  RequireArgument(u->size() == n, "SolveAtFixedLambda: u has size " + std::to_string(u->size()) +
                                      ", the problem " + std::to_string(n) + " unknowns");
  Vector residual(n), jacobian_lambda(n), delta(n);
  Matrix jacobian(n, n);
  BorderedLu lu;  // the same dense and sparse paths as the bordered systems
  lu.SetSparse(options.sparse_above, options.sparse_density);
  NewtonMonitor monitor{NewtonTolerance(problem, options, *u)};
  for (int k = 0; k < 4 * options.max_newton_iterations; ++k) {
    if (!problem.Evaluate(*u, lambda, &residual, &jacobian, nullptr)) return false;
    if (!lu.compute(jacobian)) return false;
    residual = -residual;
    lu.solve(residual, &delta);
    *u += delta;
    if (iterations != nullptr) *iterations = k + 1;
    switch (monitor.Update(delta.lpNorm<Eigen::Infinity>())) {
      case NewtonMonitor::kConverged: return true;
      case NewtonMonitor::kDiverged: return false;
      case NewtonMonitor::kContinue: break;
    }
  }
  return false;
}

bool SolveOnHyperplane(const ContinuationProblem& problem, const Vector& normal, Vector* u,
                       double* lambda, const ContinuationOptions& options, int* iterations) {
  const int n = problem.num_unknowns();
  RequireArgument(u->size() == n && normal.size() == n + 1 && normal.norm() > 0.0,
                  "SolveOnHyperplane: u or the normal does not match the problem's unknowns");
  Workspace ws;
  ws.lu.SetSparse(options.sparse_above, options.sparse_density);
  ws.Resize(n);
  Vector y;
  int used = 0;
  const bool ok = Correct(problem, ws, normal.normalized(), Stack(*u, *lambda), options, &y, &used);
  if (iterations != nullptr) *iterations = used;
  if (!ok) return false;
  *u = y.head(n);
  *lambda = y[n];
  return true;
}

Branch Continue(ContinuationProblem& problem, const Vector& u0, double lambda0,
                const ContinuationOptions& options, ContinuationObserver* observer) {
  RequireValid(options, "ContinuationOptions");
  RequireArgument(u0.size() == problem.num_unknowns(),
                  "Continue: u0 has size " + std::to_string(u0.size()) + ", the problem " +
                      std::to_string(problem.num_unknowns()) + " unknowns");
  const auto start = std::chrono::steady_clock::now();
  Branch branch;
  ContinuationSummary& summary = branch.summary;
  summary.message.clear();
  Workspace ws;
  ws.lu.SetSparse(options.sparse_above, options.sparse_density);
  ws.Resize(problem.num_unknowns());
  const auto finish = [&](ContinuationTermination termination, const std::string& message) {
    summary.termination = termination;
    summary.message = message;
    summary.points = static_cast<int>(branch.points.size());
    summary.evaluations += ws.evaluations;
    summary.factorisations += ws.factorisations;
    summary.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return std::move(branch);  // every call is a return: no copy of the points
  };

  Vector u = u0;
  int iterations = 0;
  // Each of the start's Newton iterations evaluates the Jacobian and factorises it.
  const auto count_start = [&](int start_iterations) {
    summary.evaluations += start_iterations;
    summary.factorisations += start_iterations;
  };
  const bool solved = SolveAtFixedLambda(problem, lambda0, &u, options, &iterations);
  count_start(iterations);
  // The start's discretisation is a guess (harmonic balance starts at 12 harmonics, and the
  // benchmark curve's first orbit needs 6): adapted here, the first tangent and step are
  // made at the right size instead of being carried over after the first step.
  if (solved && problem.Adapt(u, lambda0)) {
    ++summary.adaptations;
    summary.newton_iterations += iterations;
    u = problem.Remap(u);
    ws.Resize(problem.num_unknowns());
    const bool resolved = SolveAtFixedLambda(problem, lambda0, &u, options, &iterations);
    count_start(iterations);
    if (!resolved) {
      return finish(ContinuationTermination::kInitialPointFailed,
                    "Newton did not converge at lambda = " + FormatValue(lambda0) +
                        " after refining the discretisation");
    }
  }
  if (!solved) {
    // At a fold in lambda (a branch that has just been switched onto, a start next to the
    // turning point of a locus) Newton at fixed lambda is nearly singular and may wander, yet
    // the start may already be on the branch: accept it if its residual says so.
    Vector residual;
    summary.newton_iterations += iterations;
    u = u0;
    iterations = 0;
    ++summary.evaluations;
    if (!problem.Evaluate(u, lambda0, &residual, nullptr, nullptr) ||
        !(residual.lpNorm<Eigen::Infinity>() <= NewtonTolerance(problem, options, u))) {
      return finish(ContinuationTermination::kInitialPointFailed,
                    "Newton did not converge at lambda = " + FormatValue(lambda0));
    }
  }
  summary.newton_iterations += iterations;
  Vector y = Stack(u, lambda0);
  Vector t;
  Vector orientation = Vector::Zero(y.size());
  orientation[ws.n] = options.direction;
  if (!Tangent(problem, ws, y, orientation, &t)) {
    return finish(ContinuationTermination::kInitialPointFailed, "no tangent at the first point");
  }
  branch.points.push_back(MakePoint(problem, y, t, iterations));
  branch.points.back().orientation = Orientation(ws, t);
  if (observer != nullptr && !observer->OnPoint(branch.points.back(), 0)) {
    return finish(ContinuationTermination::kObserverStopped, observer->StopReason());
  }

  double h = LambdaLimitedStep(options, t, options.initial_step);
  Vector y_new, t_new, predictor;
  // dt/ds over the last step (empty when unknown: at the start or after a retreat; across a
  // change of size, from the last tangent remapped, as the turn check takes it). Where residuals
  // are exact to rounding (harmonic balance) the predictor is the branch's second-order expansion y
  // + h t + h^2/2 dt/ds: the tangent line alone leaves the corrector the curvature's h^2/2 to
  // remove. On the benchmark curve the first residuals fell fourfold where the branch bends
  // smoothly (225 -> 210 evaluations, -2.8 % of the instructions); `jumps` took up to 25 % fewer
  // evaluations in 18 cases, with the same folds. Shooting keeps the tangent line: its tangents
  // carry the integrator's noise, which the difference quotient amplifies; with it, its noisy folds
  // and sigma_star moved by 1.4e-8 and 1.3e-8 and a deeply bouncing curve stalled at omega = 0.233.
  Vector bend;
  const bool curved_predictor = problem.CheapResidual();
  // The stall guard's window: per accepted point, its step and the rejections before it.
  std::deque<std::pair<double, int>> recent;
  int rejected_since_point = 0;
  while (true) {
    if (static_cast<int>(branch.points.size()) >= options.max_points) {
      return finish(ContinuationTermination::kMaxPoints, "");
    }
    predictor = y + h * t;  // into the loop's buffer (sized once per discretisation)
    if (bend.size() == y.size()) predictor += (0.5 * h * h) * bend;
    int orientation_new = 0;
    double angle = 0.0, h_used = h;
    // A step that failed its checks: tried again from the last point, half as long.
    const auto reject_step = [&] {
      ++summary.rejected_steps;
      ++rejected_since_point;
      h = std::max(0.5 * h, options.min_step);
    };
    // Corrects on the hyperplane lambda = bound from pred, into y_new and t_new (oriented
    // along t).
    const auto land = [&](const Vector& pred, double bound, double max_distance) {
      const Vector normal = Vector::Unit(ws.n + 1, ws.n);
      const bool ok =
          Correct(problem, ws, normal, pred, options, &y_new, &iterations, max_distance) &&
          TangentAfterCorrection(problem, ws, y_new, normal, &t_new, kPointTangentTolerance);
      summary.newton_iterations += iterations;
      if (!ok) return false;
      if (t_new.dot(t) < 0.0) t_new = -t_new;
      orientation_new = Orientation(ws, t_new);
      y_new[ws.n] = bound;  // exact, not to rounding
      return true;
    };
    // A predictor beyond the window's bound: the step is first tried as a landing on the bound
    // itself, corrected on the hyperplane lambda = bound from the tangent line's crossing of
    // it. That saves the corrector at the far point, and the landing from there (the
    // benchmark curve's last point took 13 evaluations). It must pass the checks of any step;
    // else (a fold just before the bound, a corrector that wanders) the step is taken as any
    // other, and lands afterwards.
    const double lambda_predicted = predictor[ws.n];
    bool landed = false, refining = false;
    if ((lambda_predicted > options.lambda_max || lambda_predicted < options.lambda_min) &&
        t[ws.n] != 0.0) {
      const double bound =
          lambda_predicted > options.lambda_max ? options.lambda_max : options.lambda_min;
      const double h_bound = (bound - y[ws.n]) / t[ws.n];
      if (h_bound > 0.0 && h_bound <= h) {
        Vector pred = y + h_bound * t;
        pred[ws.n] = bound;
        landed = land(pred, bound, 2.0 * options.max_corrector_distance * h_bound);
        if (landed) {
          angle = AngleBetween(t, t_new);
          landed = angle <= options.max_tangent_angle &&
                   (y_new - pred).norm() <= options.max_corrector_distance * h_bound;
        }
        if (landed) h_used = h_bound;
      }
    }
    if (!landed) {
      // The corrected point is rejected below if it lies further than max_corrector_distance h
      // from the predictor; a corrector that wanders twice as far gives up early (past the
      // benchmark curve's upper fold Newton went on to a point 0.2 away in lambda from a
      // predictor 0.025 from the last point).
      const double max_distance =
          h > options.min_step ? 2.0 * options.max_corrector_distance * h : INFINITY;
      const bool corrected =
          Correct(problem, ws, t, predictor, options, &y_new, &iterations, max_distance);
      summary.newton_iterations += iterations;
      // A point whose discretisation is about to change gets its tangent there (carry,
      // below), and the angle check with it; the held factorisation's null vector (0.09 off
      // on the benchmark curve, made a chord step or more away) only orients the carry.
      refining = corrected && y_new[ws.n] <= options.lambda_max &&
                 y_new[ws.n] >= options.lambda_min &&
                 problem.WouldAdapt(y_new.head(ws.n), y_new[ws.n]);
      bool accepted = corrected && (refining ? ws.factored && NullVectorOfFactorisation(ws, &t_new)
                                             : TangentAfterCorrection(problem, ws, y_new, t, &t_new,
                                                                      kPointTangentTolerance));
      if (accepted && refining && t_new.dot(t) < 0.0) t_new = -t_new;  // as TangentAfter...
      orientation_new = accepted ? Orientation(ws, t_new) : 0;
      angle = accepted && !refining ? AngleBetween(t, t_new) : 0.0;
      // At the minimum step the angle check is waived, to pass a point where the corrector
      // fails at every longer step (the tangent keeps the direction of travel there).
      if (accepted && angle > options.max_tangent_angle && h > options.min_step) accepted = false;
      // A resolved step moves the corrector about curvature h^2 / 2 off the predictor; a jump
      // to another part of the curve (whose tangent may look alike) moves it much further.
      if (accepted && (y_new - predictor).norm() > options.max_corrector_distance * h &&
          h > options.min_step) {
        accepted = false;
      }
      if (!accepted) {
        if (h <= options.min_step) {
          ++summary.rejected_steps;
          return finish(ContinuationTermination::kStepTooSmall,
                        "the corrector failed at lambda = " + FormatValue(y[ws.n]) +
                            " with the minimum step " + FormatValue(options.min_step));
        }
        reject_step();
        continue;
      }
    }

    const int index = static_cast<int>(branch.points.size()) - 1;
    // Leaving the parameter window: end exactly on the bound.
    const double lambda_new = y_new[ws.n];
    const bool beyond =
        landed || lambda_new > options.lambda_max || lambda_new < options.lambda_min;
    if (beyond && !landed) {
      const double bound =
          lambda_new > options.lambda_max ? options.lambda_max : options.lambda_min;
      // Both ends and tangents are known: the Hermite interpolant's crossing of the bound is
      // a predictor good to the step's fourth order, corrected on the hyperplane lambda = bound.
      const Vector y_far = y_new, t_far = t_new;
      const Segment segment{problem, ws, options, y, t, &y_far, &t_far, h};
      double lo = 0.0, hi = h;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        ((segment.PredictorAt(mid, ws.n) - bound) * (y[ws.n] - bound) > 0.0 ? lo : hi) = mid;
      }
      const double s_bound = 0.5 * (lo + hi);
      Vector pred = segment.Predictor(s_bound);
      pred[ws.n] = bound;
      if (!land(pred, bound, INFINITY)) {
        // The branch does leave the window in this step; only the landing exactly on the
        // bound failed (it may be a fold there, or noise): the points so far stand.
        return finish(ContinuationTermination::kReachedBoundary,
                      "left the window within a step of the last point; could not land on the "
                      "bound lambda = " + FormatValue(bound));
      }
      h_used = s_bound;
    }
    BranchPoint point = MakePoint(problem, y_new, t_new, iterations);
    point.orientation = orientation_new;
    // Carries a point (and its tangent) to the current discretisation and corrects it there.
    const auto carry = [&](BranchPoint* p) {
      ws.Resize(problem.num_unknowns());
      Vector tangent(ws.n + 1);
      tangent << problem.Remap(p->tangent.head(p->tangent.size() - 1)),
          p->tangent[p->tangent.size() - 1];
      tangent.normalize();
      const Vector guess = Stack(problem.Remap(p->u), p->lambda);
      Vector yc, tc;
      int carried_iterations = 0;
      if (!Correct(problem, ws, tangent, guess, options, &yc, &carried_iterations) ||
          !TangentAfterCorrection(problem, ws, yc, tangent, &tc, kPointTangentTolerance)) {
        return false;
      }
      *p = MakePoint(problem, yc, tc, carried_iterations);
      p->orientation = Orientation(ws, tc);
      return true;
    };
    const auto refinement_failed = [&](double lambda) {
      return finish(ContinuationTermination::kStepTooSmall,
                    "the corrector failed after refining the discretisation at lambda = " +
                        FormatValue(lambda));
    };
    // When the refined discretisation cannot be corrected at the new point (e.g. the step
    // went into contact loss, where harmonic balance needs far more harmonics), the step is
    // retried shorter from the last point, carried to the refined discretisation.
    const auto retreat = [&]() {
      BranchPoint last = branch.points.back();
      if (h <= options.min_step || !carry(&last)) return false;
      branch.points.back() = last;
      y = Stack(last.u, last.lambda);
      t = last.tangent;
      bend.resize(0);
      h = std::max(0.5 * h, options.min_step);
      ++summary.rejected_steps;
      return true;
    };
    // The angle check skipped above, between t and the tangent made at the point.
    const auto turned_too_far = [&](const Vector& tangent) {
      Vector before(tangent.size());
      before << problem.Remap(t.head(t.size() - 1)), t[t.size() - 1];
      angle = AngleBetween(before.normalized(), tangent);
      return angle > options.max_tangent_angle && h > options.min_step;
    };
    if (!beyond && problem.Adapt(point.u, point.lambda)) {
      ++summary.adaptations;
      if (!carry(&point) || (refining && turned_too_far(point.tangent))) {
        if (retreat()) continue;
        return refinement_failed(point.lambda);
      }
    } else if (refining) {
      // WouldAdapt said otherwise (it is only a hint): the tangent at this discretisation.
      if (!TangentAfterCorrection(problem, ws, y_new, t, &t_new, kPointTangentTolerance)) {
        return finish(ContinuationTermination::kStepTooSmall,
                      "no tangent at lambda = " + FormatValue(y_new[ws.n]));
      }
      point.tangent = t_new;
      point.orientation = Orientation(ws, t_new);
      if (turned_too_far(t_new)) {
        reject_step();
        continue;
      }
    }
    bool retried = false;
    const size_t events_before = branch.events.size();
    // Most steps contain no event: the start point need not then be carried to a refined
    // discretisation.
    if (options.locate_events && !SignChanges(options, branch.points.back(), point).empty()) {
      // Events are located at the end point's discretisation; if an event itself needs a
      // finer one (a fold or grazing orbit may be the hardest point of the segment), refine
      // and locate again. An event point is only ever refined, up to the problem's finest
      // discretisation, so the passes end; the bound only guards against a problem that
      // refines forever, and the events of the last pass stand. (A bound of three passes had
      // dropped the events of a segment that asked for a fourth: a grazing orbit of the
      // paper's rig whose segment started at 11 harmonics and needed 128.)
      constexpr int kMaxPasses = 16;
      std::vector<std::pair<int, double>> roots;  // each pass starts where the last found
      for (int pass = 0;; ++pass) {
        BranchPoint start_point = branch.points.back();
        const bool same = start_point.u.size() == problem.num_unknowns() &&
                          start_point.discretisation == problem.discretisation();
        if (!same && !carry(&start_point)) {
          return refinement_failed(start_point.lambda);
        }
        const size_t first = branch.events.size();
        const double s_end = start_point.tangent.dot(Stack(point.u, point.lambda) -
                                                     Stack(start_point.u, start_point.lambda));
        LocateEvents(problem, ws, options, start_point, point, s_end > 0.0 ? s_end : h_used,
                     index, &branch.events, &roots);
        bool refined = false;
        for (size_t e = first; e < branch.events.size() && !refined && pass + 1 < kMaxPasses; ++e) {
          refined = problem.Adapt(branch.events[e].point.u, branch.events[e].point.lambda,
                                  AdaptPurpose::kEventPoint);
        }
        if (!refined) break;
        ++summary.adaptations;
        branch.events.resize(first);
        if (!carry(&point)) {
          retried = retreat();
          if (retried) break;
          return refinement_failed(point.lambda);
        }
      }
    }
    if (retried) {
      branch.events.resize(events_before);
      continue;
    }
    y_new = Stack(point.u, point.lambda);
    t_new = point.tangent;
    branch.points.push_back(std::move(point));
    if (curved_predictor && h_used > 0.0) {
      if (t_new.size() == t.size()) {
        bend = (t_new - t) / h_used;
      } else {
        // Harmonic balance changes H at a quarter of the benchmark curve's points, mostly
        // where the branch bends most; there the tangent line alone had left the corrector
        // first steps of 8e-2. Ten curves: 2752 -> 2640 evaluations; the rig's 530 -> 498.
        Vector before(t_new.size());
        before << problem.Remap(t.head(t.size() - 1)), t[t.size() - 1];
        bend = (t_new - before) / h_used;
      }
    } else {
      bend.resize(0);
    }
    y = y_new;
    t = t_new;
    if (observer != nullptr &&
        !observer->OnPoint(branch.points.back(), static_cast<int>(branch.points.size()) - 1)) {
      return finish(ContinuationTermination::kObserverStopped, observer->StopReason());
    }
    if (beyond) return finish(ContinuationTermination::kReachedBoundary, "");
    if (options.stall_points > 0) {
      // The creep this catches: a step fails, halves down to ~min_step, then doubles over a
      // dozen points until it fails again; the points advance by a few times the step at
      // which it fails.
      recent.emplace_back(h_used, rejected_since_point);
      if (static_cast<int>(recent.size()) > options.stall_points) recent.pop_front();
      double advance = 0.0;
      int rejections = 0;
      for (const auto& [step, rejected] : recent) {
        advance += step;
        rejections += rejected;
      }
      if (static_cast<int>(recent.size()) == options.stall_points &&
          2 * rejections >= options.stall_points && advance < options.initial_step) {
        return finish(ContinuationTermination::kStalled,
                      "the last " + std::to_string(options.stall_points) + " points came after " +
                          std::to_string(rejections) + " failed steps and advanced only " +
                          FormatValue(advance) + " in arclength, to lambda = " +
                          FormatValue(y[ws.n]));
      }
    }
    rejected_since_point = 0;
    if (options.stop_after_folds > 0) {
      const auto folds = std::count_if(branch.events.begin(), branch.events.end(),
                                       [](const Event& e) { return e.type == EventType::kFold; });
      if (folds >= options.stop_after_folds) {
        return finish(ContinuationTermination::kFoldsFound, "");
      }
    }

    double growth = iterations <= 1
                        ? options.max_step_growth
                        : std::clamp(static_cast<double>(options.target_newton_iterations) /
                                         iterations,
                                     0.5, options.max_step_growth);
    if (angle > 0.5 * options.max_tangent_angle) growth = std::min(growth, 1.0);
    h = std::clamp(h * growth, options.min_step, options.max_step);
    h = LambdaLimitedStep(options, t, h);
    h = MonitorGuardedStep(options, branch.points, h_used, h);
  }
}

}  // namespace hertzcont
