#pragma once
/// Linear-algebra vocabulary of hertzcont: Eigen's dynamic double vectors and matrices.
#include <Eigen/Core>

namespace hertzcont {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

/// True when every entry is finite. x * 0 is 0 for finite x and NaN otherwise, so one
/// vectorised sum decides; Eigen's allFinite() compares entry by entry with a branch each
/// (a quarter of harmonic balance's own Jacobian time went into that check).
template <typename Derived>
bool AllFinite(const Eigen::DenseBase<Derived>& m) {
  return (m.derived().array() * 0.0).sum() == 0.0;
}

}  // namespace hertzcont
