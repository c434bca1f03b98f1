#pragma once
/// Options of the pseudo-arclength continuation.
#include <limits>
#include <string>

namespace hertzcont {

struct ContinuationOptions {
  double initial_step{0.02};    ///< arclength of the first step (in the (u, lambda) norm)
  double min_step{1e-7};        ///< below this a failing step ends the run
  double max_step{1.0};         ///< upper bound of the arclength step
  /// Upper bound of the step's change of lambda, h |t_lambda| (infinite: none). A resonance
  /// narrower than a step in lambda can be passed over with both ends on one branch;
  /// HertzFrequencyResponse sets 5 zeta.
  double max_lambda_step{std::numeric_limits<double>::infinity()};
  double lambda_min{-std::numeric_limits<double>::infinity()};  ///< stop below
  double lambda_max{std::numeric_limits<double>::infinity()};   ///< stop above
  int direction{+1};            ///< initial sign of d lambda / ds
  int max_points{5000};
  int max_newton_iterations{8};
  /// Newton stops when its estimated error (inf-norm of the remaining correction) is below
  /// this times max(1, ContinuationProblem::ToleranceScale(u)) (shooting: relative to |u|).
  double newton_tolerance{1e-11};
  /// Newton iterations the step controller aims at: fewer grow the step, more shrink it.
  int target_newton_iterations{5};
  /// Radians between successive tangents (else the step halves). Larger steps risk jumping
  /// to a neighbouring branch; 0.6 holds on the benchmark curves with margin.
  double max_tangent_angle{0.6};
  /// A corrected point further than this times the step from its predictor is rejected (the
  /// corrector has jumped to another part of the branch).
  double max_corrector_distance{0.3};
  double max_step_growth{2.0};
  /// For problems with a cheap residual (ContinuationProblem::CheapResidual), the corrector
  /// keeps the factorisation it holds (the last point's, then its own), with Broyden's
  /// updates, while each quasi-Newton step shrinks the correction by this factor or more; a
  /// slower one brings a fresh factorisation (0: Newton's factorisation at every iteration).
  /// The benchmark curve then takes 73 factorisations instead of 143 (docs/performance.md).
  double chord_contraction{0.25};
  /// The run ends as stalled when the last stall_points points came after at least half as
  /// many rejected steps and together advanced less than initial_step in arclength (0:
  /// never). A corrector that fails at every longer step otherwise creeps on at tiny steps
  /// for thousands of points (harmonic balance deep in contact loss took 21 s to give up).
  int stall_points{50};
  bool locate_events{true};
  /// Where a monitor heads for zero, the next step goes no further than its extrapolated
  /// zero: two sign changes within one step (a narrow tongue, a brief contact loss) would
  /// show none at its ends.
  bool guard_monitors{true};
  /// Folds among the events (false: only the monitors' sign changes are located, e.g. on a
  /// path that only searches for a grazing orbit).
  bool locate_folds{true};
  /// Branch points among the events (where the bordered Jacobian's determinant changes sign).
  bool locate_branch_points{true};
  /// Stop once this many folds have been located (0: never), e.g. to find two jumps quickly.
  int stop_after_folds{0};
  /// Events are bisected along the branch until the arclength bracket is below this...
  double event_tolerance{1e-9};
  /// ...or, for folds, until the tangent's lambda component is below this. The fold's lambda
  /// error is then of order its square over lambda'' (tiny), but the arclength error, and so
  /// the error of the fold's state, is of order it over lambda'', which can be 1e-2.
  double fold_tangent_tolerance{1e-12};

  /// Bordered systems larger than this (0: never) with fewer than sparse_density of their
  /// entries nonzero are factorised by sparse LU instead of dense LU: harmonic balance of a
  /// chain, whose degrees of freedom couple only to their neighbours, is block-tridiagonal.
  int sparse_above{400};
  double sparse_density{0.15};

  bool IsValid(std::string* why) const;
};

}  // namespace hertzcont
