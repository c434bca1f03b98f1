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

// Right-looking elimination, two pivots per pass: columns k and k + 1 are factored first, then
// the later columns take both rank-one updates in one sweep down their contiguous entries
// (Eigen is column-major), two columns per sweep: each entry is loaded and stored once per
// two pivots instead of once per pivot, and the pivot columns once per two columns. The
// subtractions and their order are those of one pivot at a time, so are the results, to the
// bit. Row swaps go across the whole matrix, so that solve() applies the permutation once.
__attribute__((target_clones("avx2", "default"))) bool SmallLu::Factor() {
  const int n = static_cast<int>(lu_.rows());
  pivot_.resize(static_cast<size_t>(n));
  inverse_diagonal_.resize(static_cast<size_t>(n));
  swaps_ = 0;
  double* m = lu_.data();
  const auto column = [&](int j) { return m + static_cast<ptrdiff_t>(j) * n; };
  // Partial pivoting in column k (rows k..n-1), then its multipliers below the diagonal. A
  // row swap commutes with the updates still pending from earlier pivots: both rows carry
  // their multipliers along.
  const auto pivot_and_scale = [&](int k) {
    double* col_k = column(k);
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
    return true;
  };
  int k = 0;
  for (; k + 1 < n; k += 2) {
    if (!pivot_and_scale(k)) return false;
    const double* __restrict l0 = column(k);
    {
      double* __restrict c = column(k + 1);
      const double f0 = c[k];
      for (int i = k + 1; i < n; ++i) c[i] -= f0 * l0[i];
    }
    if (!pivot_and_scale(k + 1)) return false;
    const double* __restrict l1 = column(k + 1);
    const double l0_next = l0[k + 1];  // after the second pivot's row swap
    int j = k + 2;
    for (; j + 1 < n; j += 2) {
      double* __restrict c = column(j);
      double* __restrict d = c + n;
      const double f0 = c[k], g0 = d[k];
      const double f1 = c[k + 1] - f0 * l0_next, g1 = d[k + 1] - g0 * l0_next;
      c[k + 1] = f1;
      d[k + 1] = g1;
      for (int i = k + 2; i < n; ++i) {
        const double a0 = l0[i], a1 = l1[i];
        c[i] = (c[i] - f0 * a0) - f1 * a1;
        d[i] = (d[i] - g0 * a0) - g1 * a1;
      }
    }
    if (j < n) {
      double* __restrict c = column(j);
      const double f0 = c[k];
      const double f1 = c[k + 1] - f0 * l0_next;
      c[k + 1] = f1;
      for (int i = k + 2; i < n; ++i) c[i] = (c[i] - f0 * l0[i]) - f1 * l1[i];
    }
  }
  return k == n || pivot_and_scale(k);  // the last pivot, when n is odd: nothing after it
}

__attribute__((target_clones("avx2", "default"))) void SmallLu::solve(const Vector& b,
                                                                       Vector* x) const {
  const int n = rows();
  if (x != &b) *x = b;  // sized once: no allocation after the first solve
  double* __restrict y = x->data();
  for (int k = 0; k < n; ++k) std::swap(y[k], y[pivot_[static_cast<size_t>(k)]]);
  const double* __restrict m = lu_.data();
  const double* __restrict inverse_diagonal = inverse_diagonal_.data();
  const auto column = [&](int j) { return m + static_cast<ptrdiff_t>(j) * n; };
  // L y = P b, then U x = y, by columns (axpy down each column), four columns per sweep: a
  // column at a time, each sweep waited on the last one's store of the next entry, and at
  // these sizes the solves were bound by that latency. The four entries are solved first,
  // then their updates go down the rest in one sweep, subtracted in the same order as one
  // column at a time, so the results are the same to the bit. No alias checks (restrict),
  // no division on the chain.
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    const double *c0 = column(j), *c1 = c0 + n, *c2 = c1 + n, *c3 = c2 + n;
    const double a0 = y[j];
    const double a1 = y[j + 1] - a0 * c0[j + 1];
    const double a2 = (y[j + 2] - a0 * c0[j + 2]) - a1 * c1[j + 2];
    const double a3 = ((y[j + 3] - a0 * c0[j + 3]) - a1 * c1[j + 3]) - a2 * c2[j + 3];
    y[j + 1] = a1;
    y[j + 2] = a2;
    y[j + 3] = a3;
    // A null vector's right-hand side is a unit vector: its leading entries stay zero.
    if (a0 == 0.0 && a1 == 0.0 && a2 == 0.0 && a3 == 0.0) continue;
    for (int i = j + 4; i < n; ++i) {
      y[i] = (((y[i] - a0 * c0[i]) - a1 * c1[i]) - a2 * c2[i]) - a3 * c3[i];
    }
  }
  for (; j < n; ++j) {
    const double* col = column(j);
    const double yj = y[j];
    if (yj == 0.0) continue;
    for (int i = j + 1; i < n; ++i) y[i] -= yj * col[i];
  }
  j = n - 1;
  for (; j >= 3; j -= 4) {
    const double *c0 = column(j), *c1 = c0 - n, *c2 = c1 - n, *c3 = c2 - n;
    const double a0 = y[j] * inverse_diagonal[j];
    const double a1 = (y[j - 1] - a0 * c0[j - 1]) * inverse_diagonal[j - 1];
    const double a2 = ((y[j - 2] - a0 * c0[j - 2]) - a1 * c1[j - 2]) * inverse_diagonal[j - 2];
    const double a3 =
        (((y[j - 3] - a0 * c0[j - 3]) - a1 * c1[j - 3]) - a2 * c2[j - 3]) * inverse_diagonal[j - 3];
    y[j] = a0;
    y[j - 1] = a1;
    y[j - 2] = a2;
    y[j - 3] = a3;
    for (int i = 0; i < j - 3; ++i) {
      y[i] = (((y[i] - a0 * c0[i]) - a1 * c1[i]) - a2 * c2[i]) - a3 * c3[i];
    }
  }
  for (; j >= 0; --j) {
    const double* col = column(j);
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
