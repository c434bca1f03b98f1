#pragma once
// Internal to the continuation driver (not installed): events along a segment of the branch
// between two points (folds, branch points, the monitors' sign changes), each located by a
// bracketing root search on correctors inside the segment.
#include <utility>
#include <vector>

#include "hertzcont/continuation/detail/corrector.h"

namespace hertzcont::detail {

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
  double StationaryLambda() const;

  // The corrected point at s, into *y (and its tangent into *t). With t_near, *y holds a
  // corrected point nearby and t_near its tangent: where residuals are exact to rounding
  // (harmonic balance), Newton then starts from that tangent line's crossing of the
  // hyperplane, far closer to the branch than the interpolant once a search has closed in (the
  // benchmark curve's fold searches: the interpolant 4.8e-4 off at every estimate). Shooting's
  // tangents carry the integrator's noise, and its impacting fold went unlocated from them.
  bool At(double s, Vector* y, Vector* t, int* orientation = nullptr, double* log_abs_det = nullptr,
          const Vector* t_near = nullptr) const;
};

// Sign changes between points a and b of the tangent's lambda component (folds: -1) and of
// each monitor (its index), with the values at both ends. The values are those of the points'
// own discretisations, which need not be the same.
std::vector<std::pair<int, std::pair<double, double>>> SignChanges(
    const ContinuationOptions& options, const BranchPoint& a, const BranchPoint& b);

// Locates the sign changes of the tangent's lambda component (folds) and of each monitor
// between points a and b (b at arclength h from a along ta), both on the current
// discretisation. `roots` holds, for each sign change (its `which`), where along the segment
// its event was found: as it comes in, those of an earlier pass over the same segment on a
// coarser discretisation, where each search starts; as it goes out, this pass's.
void LocateEvents(const ContinuationProblem& problem, Workspace& ws,
                  const ContinuationOptions& options, const BranchPoint& a, const BranchPoint& b,
                  double h, int index, std::vector<Event>* events,
                  std::vector<std::pair<int, double>>* roots);

}  // namespace hertzcont::detail
