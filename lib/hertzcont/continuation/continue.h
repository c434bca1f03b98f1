#pragma once
/// Pseudo-arclength continuation of F(u, lambda) = 0: tangent predictor (with the branch's
/// curvature where residuals are exact to rounding, ContinuationProblem::CheapResidual),
/// Newton corrector on the bordered system, adaptive step, fold and monitor events located by
/// a bracketing root search (a bracket closing on a jump of the test function is no root).
#include "hertzcont/continuation/branch.h"
#include "hertzcont/continuation/continuation_options.h"

namespace hertzcont {

/// Corrects (u0, lambda0) at fixed lambda, then continues. The problem may adapt its
/// discretisation between points (hence non-const). Throws std::invalid_argument on invalid
/// options or a u0 of the wrong size; numerical failure is reported in the summary.
Branch Continue(ContinuationProblem& problem, const Vector& u0, double lambda0,
                const ContinuationOptions& options = {}, ContinuationObserver* observer = nullptr);

/// Newton on F(u, lambda) = 0 restricted to the hyperplane through (u, lambda) with the given
/// normal (size n + 1): where a branch crosses it, lambda free. Off a branch point along the
/// new branch's direction it lands on that branch. Returns false if it did not converge.
bool SolveOnHyperplane(const ContinuationProblem& problem, const Vector& normal, Vector* u,
                       double* lambda, const ContinuationOptions& options = {},
                       int* iterations = nullptr);

/// Newton on F(u, lambda) = 0 at fixed lambda; returns false if it did not converge.
bool SolveAtFixedLambda(const ContinuationProblem& problem, double lambda, Vector* u,
                        const ContinuationOptions& options = {}, int* iterations = nullptr);

}  // namespace hertzcont
