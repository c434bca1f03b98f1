#include "hertzcont/continuation/continue.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <stdexcept>

#include "hertzcont/continuation/detail/corrector.h"
#include "hertzcont/continuation/detail/events.h"
#include "hertzcont/core/check.h"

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

using detail::AngleBetween;
using detail::Correct;
using detail::Evaluate;
using detail::kPointTangentTolerance;
using detail::LocateEvents;
using detail::MakePoint;
using detail::NewtonMonitor;
using detail::NewtonTolerance;
using detail::NullVectorOfFactorisation;
using detail::Orientation;
using detail::Segment;
using detail::SignChanges;
using detail::Stack;
using detail::Tangent;
using detail::TangentAfterCorrection;
using detail::Workspace;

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
