#include "hertzcont/continuation/detail/events.h"

#include <algorithm>
#include <cmath>

#include "hertzcont/core/find_root.h"

namespace hertzcont::detail {

double Segment::StationaryLambda() const {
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

bool Segment::At(double s, Vector* y, Vector* t, int* orientation, double* log_abs_det,
                 const Vector* t_near) const {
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

namespace {

EventType TypeOf(MonitorKind kind) {
  switch (kind) {
    case MonitorKind::kGrazing:
      return EventType::kGrazing;
    case MonitorKind::kStability:
      return EventType::kStabilityChange;
    case MonitorKind::kPeriodDoubling:
      return EventType::kPeriodDoubling;
    case MonitorKind::kOther:
      return EventType::kOther;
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

}  // namespace

std::vector<std::pair<int, std::pair<double, double>>> SignChanges(
    const ContinuationOptions& options, const BranchPoint& a, const BranchPoint& b) {
  std::vector<std::pair<int, std::pair<double, double>>> changes;
  const double a_lambda = a.tangent[a.tangent.size() - 1];
  const double b_lambda = b.tangent[b.tangent.size() - 1];
  if (options.locate_folds && a_lambda * b_lambda < 0.0)
    changes.push_back({-1, {a_lambda, b_lambda}});
  if (options.locate_branch_points && a.orientation * b.orientation < 0) {
    changes.push_back({-2, {a.orientation, b.orientation}});
  }
  for (int i = 0; i < a.monitors.size() && i < b.monitors.size(); ++i) {
    if (a.monitors[i] * b.monitors[i] < 0.0) changes.push_back({i, {a.monitors[i], b.monitors[i]}});
  }
  return changes;
}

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
      if (which == -1)
        event.located = event.located || std::abs(t[n]) <= options.fold_tangent_tolerance;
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

}  // namespace hertzcont::detail
