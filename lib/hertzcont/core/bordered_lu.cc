#include "hertzcont/core/bordered_lu.h"

#include <cmath>
#include <cstddef>

namespace hertzcont {

// y += sign A x (A column-major, sign +1 or -1: exact), column by column in whole AVX2
// vectors where the machine has them: Eigen's product is built for SSE2 here (the library is
// not compiled for one machine). Through it the tangent refinement's products had been 3 % of
// the benchmark curve's instructions, and the decoupled solves' coupling products 3 % of its
// time.
__attribute__((target_clones("avx2", "default"))) void AddProduct(const Matrix& a, const double* x,
                                                                  double sign,
                                                                  double* __restrict y) {
  const Eigen::Index rows = a.rows();
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    const double* __restrict column = a.data() + j * rows;
    const double xj = sign * x[j];
    for (Eigen::Index i = 0; i < rows; ++i) y[i] += xj * column[i];
  }
}

void BorderedLu::Reserve(int size) {
  if (size > kSmallLuMax) dense_ = Eigen::PartialPivLU<Matrix>(size);
}

bool BorderedLu::compute(const Matrix& m) {
  core_ = -1;
  use_sparse_ = sparse_above_ > 0 && m.rows() > sparse_above_ &&
                static_cast<double>((m.array() != 0.0).count()) <
                    sparse_density_ * static_cast<double>(m.size());
  use_small_ = !use_sparse_ && m.rows() <= kSmallLuMax;
  if (use_small_) return small_.compute(m);
  if (!use_sparse_) {
    dense_.compute(m);
    return true;
  }
  matrix_ = m.sparseView();
  sparse_.compute(matrix_);
  return sparse_.info() == Eigen::Success;
}

// [a column; row^T]: straight into the small LU's buffer where that path serves (and the
// sparse test does not apply), else assembled in *bordered first (sized here: the small
// path never needs it).
bool BorderedLu::ComputeBordered(const Matrix& a, const Vector& column, const Vector& row,
                                 Matrix* bordered, int coupled) {
  const int size = static_cast<int>(a.rows()) + 1;
  const bool sparse_asked = sparse_above_ > 0 && size > sparse_above_;
  // A singular block or reduced system (not met so far) falls back to the whole matrix.
  if (coupled >= 0 && coupled + 1 < size && coupled + 1 <= kSmallLuMax && !sparse_asked &&
      (size - 1 - coupled) % 2 == 0 && ComputeDecoupled(a, column, row, coupled)) {
    return true;
  }
  core_ = -1;
  if (size <= kSmallLuMax && !sparse_asked) {
    use_sparse_ = false;
    use_small_ = true;
    return small_.ComputeBordered(a, column, row);
  }
  const int n = size - 1;
  if (bordered->rows() != size) bordered->resize(size, size);
  bordered->topLeftCorner(n, n) = a;
  bordered->topRightCorner(n, 1) = column;
  bordered->row(n) = row.transpose();
  return compute(*bordered);
}

// With the blocks' rows [0 D c_B] (their coupling to the core dropped), their unknowns are
// x_B = D^-1 (r_B - c_B x_lambda), and the core's and lambda's solve the Schur complement
// [A_CC, c_C - A_CB W; t_C^T, t_lambda - t_B . W], W = D^-1 c_B; det = det D x its det.
bool BorderedLu::ComputeDecoupled(const Matrix& a, const Vector& column, const Vector& row,
                                  int coupled) {
  const int n = static_cast<int>(a.rows()), m = n - coupled;
  core_ = coupled;
  block_inverses_.resize(2 * m);
  eliminated_.resize(m);
  blocks_sign_ = 1;
  for (int i = 0; i < m; i += 2) {
    const int r = coupled + i;
    const double p = a(r, r), q = a(r, r + 1), s = a(r + 1, r), v = a(r + 1, r + 1);
    const double det = p * v - q * s;
    if (!(det != 0.0) || !std::isfinite(det)) return false;
    double* b = block_inverses_.data() + 2 * i;
    b[0] = v / det;
    b[1] = -q / det;
    b[2] = -s / det;
    b[3] = p / det;
    if (det < 0.0) blocks_sign_ = -blocks_sign_;
    eliminated_[i] = b[0] * column[r] + b[1] * column[r + 1];
    eliminated_[i + 1] = b[2] * column[r] + b[3] * column[r + 1];
  }
  coupling_ = a.block(0, coupled, coupled, m);
  border_tail_ = row.segment(coupled, m);
  reduced_column_ = column.head(coupled);
  AddProduct(coupling_, eliminated_.data(), -1.0, reduced_column_.data());
  reduced_row_.resize(coupled + 1);
  reduced_row_.head(coupled) = row.head(coupled);
  reduced_row_[coupled] = row[n] - border_tail_.dot(eliminated_);
  use_sparse_ = false;
  use_small_ = true;
  return small_.ComputeBordered(a.topLeftCorner(coupled, coupled), reduced_column_, reduced_row_);
}

void BorderedLu::SolveDecoupled(const Vector& rhs, Vector* x) const {
  const int n = static_cast<int>(rhs.size()) - 1, m = n - core_;
  tail_.resize(m);
  for (int i = 0; i < m; i += 2) {
    const double* b = block_inverses_.data() + 2 * i;
    const double r0 = rhs[core_ + i], r1 = rhs[core_ + i + 1];
    tail_[i] = b[0] * r0 + b[1] * r1;
    tail_[i + 1] = b[2] * r0 + b[3] * r1;
  }
  reduced_rhs_.resize(core_ + 1);
  reduced_rhs_.head(core_) = rhs.head(core_);
  AddProduct(coupling_, tail_.data(), -1.0, reduced_rhs_.data());
  reduced_rhs_[core_] = rhs[n] - border_tail_.dot(tail_);
  small_.solve(reduced_rhs_, &reduced_x_);
  x->resize(n + 1);
  x->head(core_) = reduced_x_.head(core_);
  x->segment(core_, m) = tail_ - reduced_x_[core_] * eliminated_;
  (*x)[n] = reduced_x_[core_];
}

int BorderedLu::Sign(double* log_abs) const {
  if (core_ >= 0) {
    const int sign = small_.Sign(log_abs);
    for (size_t i = 0; log_abs != nullptr && i < static_cast<size_t>(block_inverses_.size());
         i += 4) {
      const double* b = block_inverses_.data() + i;
      *log_abs -= std::log(std::abs(b[0] * b[3] - b[1] * b[2]));  // det D_i = 1 / det D_i^-1
    }
    return sign * blocks_sign_;
  }
  if (use_small_) return small_.Sign(log_abs);
  if (use_sparse_) {
    if (log_abs != nullptr) *log_abs = sparse_.logAbsDeterminant();
    return static_cast<int>(sparse_.signDeterminant());
  }
  const auto& lu = dense_.matrixLU();
  int sign = dense_.permutationP().determinant() > 0 ? 1 : -1;
  double log_sum = 0.0;
  for (int i = 0; i < lu.rows(); ++i) {
    if (!(lu(i, i) != 0.0)) return 0;
    if (lu(i, i) < 0.0) sign = -sign;
    if (log_abs != nullptr) log_sum += std::log(std::abs(lu(i, i)));
  }
  if (log_abs != nullptr) *log_abs = log_sum;
  return sign;
}

}  // namespace hertzcont
