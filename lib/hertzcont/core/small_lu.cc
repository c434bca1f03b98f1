#include "hertzcont/core/small_lu.h"

#include <cmath>
#include <cstddef>
#include <utility>

namespace hertzcont {

// Right-looking elimination, column by column: every inner loop runs down a contiguous
// column (Eigen is column-major), so the compiler vectorises the rank-one updates. Row swaps
// go across the whole matrix, so that solve() applies the permutation once, up front.
__attribute__((target_clones("avx2", "default"))) bool SmallLu::compute(const Matrix& a) {
  const int n = static_cast<int>(a.rows());
  lu_ = a;
  pivot_.resize(static_cast<size_t>(n));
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
      for (int j = 0; j < n; ++j) std::swap(m[k + static_cast<ptrdiff_t>(j) * n], m[p + static_cast<ptrdiff_t>(j) * n]);
    }
    const double inverse = 1.0 / col_k[k];
    for (int i = k + 1; i < n; ++i) col_k[i] *= inverse;
    for (int j = k + 1; j < n; ++j) {
      double* col_j = m + static_cast<ptrdiff_t>(j) * n;
      const double factor = col_j[k];
      if (factor == 0.0) continue;
      for (int i = k + 1; i < n; ++i) col_j[i] -= factor * col_k[i];
    }
  }
  return true;
}

__attribute__((target_clones("avx2", "default"))) void SmallLu::solve(const Vector& b, Vector* x) const {
  const int n = rows();
  if (x != &b) *x = b;  // sized once: no allocation after the first solve
  double* y = x->data();
  for (int k = 0; k < n; ++k) std::swap(y[k], y[pivot_[static_cast<size_t>(k)]]);
  const double* m = lu_.data();
  // L y = P b, then U x = y, both by columns (axpy down each column).
  for (int j = 0; j < n; ++j) {
    const double* col = m + static_cast<ptrdiff_t>(j) * n;
    const double yj = y[j];
    if (yj == 0.0) continue;
    for (int i = j + 1; i < n; ++i) y[i] -= yj * col[i];
  }
  for (int j = n - 1; j >= 0; --j) {
    const double* col = m + static_cast<ptrdiff_t>(j) * n;
    y[j] /= col[j];
    const double yj = y[j];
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
