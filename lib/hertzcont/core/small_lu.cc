#include "hertzcont/core/small_lu.h"

#include <cmath>
#include <cstddef>
#include <utility>

namespace hertzcont {

bool SmallLu::compute(const Matrix& a) {
  lu_ = a;
  return Factor();
}

bool SmallLu::ComputeInPlace(Matrix* a) {
  lu_.swap(*a);  // O(1): the two buffers change hands
  const bool ok = Factor();
  a->resize(lu_.rows(), lu_.cols());  // allocates only when the old buffer had another size
  return ok;
}

// Right-looking elimination, column by column: every inner loop runs down a contiguous
// column (Eigen is column-major), so the compiler vectorises the rank-one updates. Row swaps
// go across the whole matrix, so that solve() applies the permutation once, up front.
__attribute__((target_clones("avx2", "default"))) bool SmallLu::Factor() {
  const int n = static_cast<int>(lu_.rows());
  pivot_.resize(static_cast<size_t>(n));
  inverse_diagonal_.resize(static_cast<size_t>(n));
  swaps_ = 0;
  double* m = lu_.data();
  for (int k = 0; k < n; ++k) {
    double* col_k = m + static_cast<ptrdiff_t>(k) * n;
    int p = k;
    double largest = std::abs(col_k[k]);
    for (int i = k + 1; i < n; ++i) {
      const double v = std::abs(col_k[i]);
      if (v > largest) {
        largest = v;
        p = i;
      }
    }
    pivot_[static_cast<size_t>(k)] = p;
    if (!(largest > 0.0) || !std::isfinite(largest)) return false;
    if (p != k) {
      ++swaps_;
      for (ptrdiff_t offset = 0; offset < static_cast<ptrdiff_t>(n) * n; offset += n) {
        std::swap(m[k + offset], m[p + offset]);
      }
    }
    const double inverse = 1.0 / col_k[k];
    inverse_diagonal_[static_cast<size_t>(k)] = inverse;
    for (int i = k + 1; i < n; ++i) col_k[i] *= inverse;
    // Two columns per pass: the pivot column is loaded once for both.
    const double* __restrict pivot_col = col_k;
    int j = k + 1;
    for (; j + 1 < n; j += 2) {
      double* __restrict c0 = m + static_cast<ptrdiff_t>(j) * n;  // never column k
      double* __restrict c1 = c0 + n;
      const double f0 = c0[k], f1 = c1[k];
      for (int i = k + 1; i < n; ++i) {
        const double pivot_entry = pivot_col[i];
        c0[i] -= f0 * pivot_entry;
        c1[i] -= f1 * pivot_entry;
      }
    }
    if (j < n) {
      double* __restrict c0 = m + static_cast<ptrdiff_t>(j) * n;
      const double f0 = c0[k];
      for (int i = k + 1; i < n; ++i) c0[i] -= f0 * pivot_col[i];
    }
  }
  return true;
}

__attribute__((target_clones("avx2", "default"))) void SmallLu::solve(const Vector& b,
                                                                       Vector* x) const {
  const int n = rows();
  if (x != &b) *x = b;  // sized once: no allocation after the first solve
  double* __restrict y = x->data();
  for (int k = 0; k < n; ++k) std::swap(y[k], y[pivot_[static_cast<size_t>(k)]]);
  const double* __restrict m = lu_.data();
  const double* __restrict inverse_diagonal = inverse_diagonal_.data();
  // L y = P b, then U x = y, both by columns (axpy down each column). The solves are
  // latency-bound at these sizes: no alias checks (restrict) and no division on the chain.
  for (int j = 0; j < n; ++j) {
    const double* col = m + static_cast<ptrdiff_t>(j) * n;
    const double yj = y[j];
    if (yj == 0.0) continue;
    for (int i = j + 1; i < n; ++i) y[i] -= yj * col[i];
  }
  for (int j = n - 1; j >= 0; --j) {
    const double* col = m + static_cast<ptrdiff_t>(j) * n;
    const double yj = y[j] * inverse_diagonal[j];
    y[j] = yj;
    for (int i = 0; i < j; ++i) y[i] -= yj * col[i];
  }
}

int SmallLu::Sign(double* log_abs) const {
  const int n = rows();
  int sign = swaps_ % 2 == 0 ? 1 : -1;
  double log_sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double d = lu_(i, i);
    if (!(d != 0.0)) return 0;
    if (d < 0.0) sign = -sign;
    log_sum += std::log(std::abs(d));
  }
  *log_abs = log_sum;
  return sign;
}

}  // namespace hertzcont
