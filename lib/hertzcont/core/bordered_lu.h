#pragma once
/// LU factorisation of continuation's bordered systems [A c; r^T] (and of plain square ones):
/// SmallLu up to kSmallLuMax rows, Eigen's dense LU above, sparse LU for large systems that
/// are mostly zeros, and a decoupled factorisation that treats all but a core of unknowns
/// as 2 x 2 blocks. All give solves and the determinant's sign and log-magnitude.
#include <Eigen/LU>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include "hertzcont/core/small_lu.h"
#include "hertzcont/core/types.h"

namespace hertzcont {

/// y += sign A x for column-major A (sign +1 or -1), in whole AVX2 vectors where the machine
/// has them.
void AddProduct(const Matrix& a, const double* x, double sign, double* y);

class BorderedLu {
 public:
  /// Up to this many rows SmallLu, 1.5-2x faster than Eigen's blocked LU at these sizes.
  static constexpr int kSmallLuMax = 64;

  /// Systems larger than `above` rows (0: never) with fewer than `density` of their entries
  /// nonzero are factorised by sparse LU (COLAMD ordering).
  void SetSparse(int above, double density) {
    sparse_above_ = above;
    sparse_density_ = density;
  }
  /// Sizes the dense path's buffers for systems of `size` rows, so that factorisations of
  /// that size allocate nothing.
  void Reserve(int size);

  /// Factorises the square m; false when it is singular (the small and sparse paths).
  bool compute(const Matrix& m);
  /// Factorises [a column; row^T]: straight into the small LU's buffer where that path serves,
  /// else assembled in *bordered first (sized here). With coupled >= 0 (and the rest of the
  /// unknowns in pairs), the unknowns from `coupled` on are taken in 2 x 2 blocks, their rows
  /// reduced to their own block and the lambda column: exact when those rows couple to
  /// nothing else, else an approximation (approximate()) whose solves the caller refines.
  /// A singular block or reduced system falls back to the whole matrix.
  bool ComputeBordered(const Matrix& a, const Vector& column, const Vector& row, Matrix* bordered,
                       int coupled);
  /// Whether the factorisation held is the decoupled one.
  bool approximate() const { return core_ >= 0; }
  /// x = M^-1 rhs into *x (of the right size, the dense paths then allocate nothing). Inline:
  /// the corrector calls it at every step.
  void solve(const Vector& rhs, Vector* x) const {
    if (core_ >= 0) {
      SolveDecoupled(rhs, x);
    } else if (use_small_) {
      small_.solve(rhs, x);
    } else if (!use_sparse_) {
      x->noalias() = dense_.solve(rhs);
    } else {
      *x = sparse_.solve(rhs);
    }
  }
  /// Sign of the determinant (0 if singular) and, unless log_abs is null, log |det|.
  int Sign(double* log_abs) const;

 private:
  bool ComputeDecoupled(const Matrix& a, const Vector& column, const Vector& row, int coupled);
  void SolveDecoupled(const Vector& rhs, Vector* x) const;

  int sparse_above_ = 0;
  double sparse_density_ = 0.0;
  bool use_sparse_ = false, use_small_ = false;
  SmallLu small_;
  Eigen::PartialPivLU<Matrix> dense_;
  Eigen::SparseMatrix<double> matrix_;
  // mutable: Eigen 3.4's SparseLU determinant queries are not const.
  mutable Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> sparse_;

  // Decoupled: small_ holds the factors of the reduced bordered system of the first core_
  // unknowns and lambda. -1: not decoupled.
  int core_ = -1;
  Matrix coupling_;        // a's rows of the core, columns of the blocks
  Vector border_tail_;     // the border's entries of the blocks
  Vector eliminated_;      // D^-1 times the lambda column's entries of the blocks (D: the blocks)
  Vector block_inverses_;  // each block's inverse, row-major, four entries per block
  int blocks_sign_ = 1;    // of det D (its log-magnitude only when asked: branch points)
  Vector reduced_column_, reduced_row_;
  mutable Vector tail_, reduced_rhs_, reduced_x_;  // solve()'s scratch
};

}  // namespace hertzcont
