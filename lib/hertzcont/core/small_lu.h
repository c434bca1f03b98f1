#pragma once
/// Partial-pivot LU of a small dense square matrix (n up to about 64), faster there than
/// Eigen's blocked PartialPivLU, whose panel and packing overheads dominate at the sizes of
/// harmonic balance's bordered systems (docs/performance.md). Buffers are sized once per n:
/// compute() and solve() then allocate nothing.
#include <vector>

#include "hertzcont/core/types.h"

namespace hertzcont {

class SmallLu {
 public:
  /// Factorises a (square) as P a = L U; false when a pivot is zero or not finite (the
  /// factors are then unusable).
  bool compute(const Matrix& a);
  /// Factorises the bordered matrix [a column; row^T] (row with a.rows() + 1 entries) as
  /// compute() would, without assembling it first. `a` may be a block of a larger matrix.
  bool ComputeBordered(const Eigen::Ref<const Matrix, 0, Eigen::OuterStride<>>& a,
                       const Vector& column, const Vector& row);
  /// x = a^-1 b, into *x (which may be b itself). It works in the object's scratch: one
  /// solve at a time per object.
  void solve(const Vector& b, Vector* x) const;
  /// The sign of det(a) (0 if singular) and, unless log_abs is null, log |det(a)|.
  int Sign(double* log_abs) const;
  int rows() const { return n_; }

 private:
  bool Factor();         // the factors in place of the copy of a
  void Shape(int rows);  // n_, ld_ and the buffer for a matrix of that many rows
  // Column-major, leading dimension ld_, from the first 32-byte boundary in store_.
  const double* Factors() const;
  double* Factors();
  int n_ = 0;
  // Columns padded to whole four-double vectors, with zeros in the padding rows: the
  // elimination's sweeps then run over aligned vectors only, without scalar remainders.
  int ld_ = 0;
  // The factors (L below the diagonal, unit diagonal implied; U on and above), after an offset
  // to a 32-byte boundary.
  std::vector<double> store_;
  std::vector<int> pivot_;    // row k was swapped with row pivot_[k] at step k
  // The steps k with pivot_[k] != k, in order: most steps of harmonic balance's diagonally
  // heavy bordered matrices keep their row (2 or 3 swaps in 40), and solve() applies only
  // these.
  std::vector<int> swapped_;
  std::vector<double> inverse_diagonal_;  // 1 / U(k, k)
  mutable std::vector<double> scratch_;   // solve()'s padded right-hand side, aligned
};

}  // namespace hertzcont
