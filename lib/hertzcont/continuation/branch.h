#pragma once
/// The result of a continuation run: points, located events and a summary.
#include <string>
#include <vector>

#include "hertzcont/continuation/continuation_problem.h"
#include "hertzcont/core/types.h"

namespace hertzcont {

struct BranchPoint {
  Vector u;
  double lambda{};
  Vector tangent;          ///< unit tangent (du/ds, dlambda/ds), size n + 1
  Vector monitors;         ///< the problem's test functions at this point
  int newton_iterations{};
  /// sign(t . w), w the null vector of [F_u F_lambda] that the bordered determinant defines
  /// (det [F_u F_lambda; b^T] = b . w): it keeps its sign through folds and changes it at
  /// simple branch points. 0 where unknown.
  int orientation{};
  /// The problem's discretisation() the point was computed at (with u's size).
  int discretisation{};
};

/// kBranchPoint: another branch crosses this one (the orientation changes sign).
enum class EventType { kFold, kGrazing, kStabilityChange, kPeriodDoubling, kBranchPoint, kOther };

/// A special point found between two branch points.
struct Event {
  EventType type{};
  int monitor{-1};        ///< index of the monitor (-1 folds, -2 branch points)
  int after_point{};      ///< the event lies between points[after_point] and the next
  BranchPoint point;      ///< the located point (tangent included)
  bool located{};         ///< true when the bracket reached event_tolerance
  double bracket{};       ///< final arclength bracket
};

enum class ContinuationTermination {
  kNotCalled,
  kReachedBoundary,  ///< lambda left [lambda_min, lambda_max]: the last point lies on it
  kMaxPoints,
  kStepTooSmall,  ///< the corrector failed even at min_step
  kInitialPointFailed,
  kFoldsFound,       ///< stop_after_folds folds were located
  kStalled,          ///< ContinuationOptions::stall_points points at tiny, rejected-first steps
  kObserverStopped,  ///< the observer's OnPoint returned false (a caller's own stop rule)
};

struct ContinuationSummary {
  ContinuationTermination termination{ContinuationTermination::kNotCalled};
  std::string message{"Continue was not called."};
  int points{};
  int rejected_steps{};
  int newton_iterations{};
  int evaluations{};       ///< residual evaluations, with or without the Jacobian
  int factorisations{};    ///< LU factorisations of the bordered Jacobian (each with its Jacobian)
  int adaptations{};       ///< discretisation changes (Adapt returned true)
  double seconds{};

  bool ok() const {
    return termination == ContinuationTermination::kReachedBoundary ||
           termination == ContinuationTermination::kMaxPoints ||
           termination == ContinuationTermination::kFoldsFound ||
           termination == ContinuationTermination::kObserverStopped;
  }
  std::string BriefReport() const;
};

struct Branch {
  std::vector<BranchPoint> points;
  std::vector<Event> events;
  ContinuationSummary summary;
};

/// Receives each accepted point (for progress reports); return false to stop the run.
class ContinuationObserver {
 public:
  virtual ~ContinuationObserver() = default;
  virtual bool OnPoint(const BranchPoint& point, int index) = 0;
  /// Why OnPoint stopped the run, for the summary's message (empty: no reason given).
  virtual std::string StopReason() const { return ""; }
};

}  // namespace hertzcont
