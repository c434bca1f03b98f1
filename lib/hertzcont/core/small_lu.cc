#include "hertzcont/core/small_lu.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <utility>

namespace hertzcont {
namespace {

constexpr int kLanes = 4;  // doubles in an AVX2 vector
constexpr std::uintptr_t kAlignment = kLanes * sizeof(double);
// GCC's vector extension: the sweeps below are written in whole vectors, which the
// auto-vectoriser did not find through the pointers into one buffer. (memcpy loads and
// stores: no aliasing rules bent; they compile to single vector moves.)
typedef double Quad __attribute__((vector_size(kAlignment)));

template <typename T>
T* AlignUp(T* p) {
  const std::uintptr_t address = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t skip = (kAlignment - address % kAlignment) % kAlignment;
  return p + skip / sizeof(double);  // malloc aligns to 16 bytes at least: skip is whole doubles
}

}  // namespace

const double* SmallLu::Factors() const { return AlignUp(store_.data()); }
double* SmallLu::Factors() { return AlignUp(store_.data()); }

void SmallLu::Shape(int rows) {
  n_ = rows;
  ld_ = (n_ + kLanes - 1) / kLanes * kLanes;
  store_.resize(static_cast<size_t>(ld_) * n_ + kLanes);  // with slack for the alignment
  scratch_.resize(static_cast<size_t>(ld_) + kLanes);
  swapped_.reserve(static_cast<size_t>(n_));
}

bool SmallLu::compute(const Matrix& a) {
  Shape(static_cast<int>(a.rows()));
  double* m = Factors();
  for (int j = 0; j < n_; ++j) {
    double* column = m + static_cast<ptrdiff_t>(j) * ld_;
    std::memcpy(column, a.data() + static_cast<ptrdiff_t>(j) * n_, sizeof(double) * n_);
    std::fill(column + n_, column + ld_, 0.0);
  }
  return Factor();
}

// The copy from a straight into the padded columns: assembling the bordered matrix first had
// copied every entry twice (2-3 % of the benchmark curve's instructions).
bool SmallLu::ComputeBordered(const Eigen::Ref<const Matrix, 0, Eigen::OuterStride<>>& a,
                              const Vector& column, const Vector& row) {
  const int inner = static_cast<int>(a.rows());
  Shape(inner + 1);
  double* m = Factors();
  for (int j = 0; j <= inner; ++j) {
    double* target = m + static_cast<ptrdiff_t>(j) * ld_;
    const double* source =
        j < inner ? a.data() + static_cast<ptrdiff_t>(j) * a.outerStride() : column.data();
    std::memcpy(target, source, sizeof(double) * static_cast<size_t>(inner));
    target[inner] = row[j];
    for (int i = inner + 1; i < ld_; ++i) target[i] = 0.0;
  }
  return Factor();
}

// Right-looking elimination, two pivots per pass: columns k and k + 1 are factored first, then
// the later columns take both rank-one updates in one sweep down their contiguous entries
// (column-major), two columns per sweep: each entry is loaded and stored once per two pivots
// instead of once per pivot, and the pivot columns once per two columns. The subtractions and
// their order are those of one pivot at a time, so are the results, to the bit.
// The sweeps start at the aligned vector holding row k + 2 and run through the padding: the
// pivot columns' entries above row k + 2 are set aside as zeros meanwhile (and their padding
// is zero), so the rows above are left as they are (x - 0 - 0 = x), and the padding stays
// zero. (The default clone, SSE2 only, was checked against the tests on its own as well.)
// Row swaps go across the whole matrix, so that solve() applies the permutation once.
__attribute__((target_clones("avx2", "default"))) bool SmallLu::Factor() {
  const int n = n_, ld = ld_;
  pivot_.resize(static_cast<size_t>(n));
  inverse_diagonal_.resize(static_cast<size_t>(n));
  swapped_.clear();  // keeps its capacity (Shape): no allocation
  double* m = Factors();
  const auto column = [&](int j) {
    return static_cast<double*>(__builtin_assume_aligned(m + static_cast<ptrdiff_t>(j) * ld, 32));
  };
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
      swapped_.push_back(k);
      for (ptrdiff_t offset = 0; offset < static_cast<ptrdiff_t>(ld) * n; offset += ld) {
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
    {
      const double* multipliers = column(k);
      double* c = column(k + 1);
      const double f0 = c[k];
      for (int i = k + 1; i < n; ++i) c[i] -= f0 * multipliers[i];
    }
    if (!pivot_and_scale(k + 1)) return false;
    double* l0 = column(k);
    double* l1 = column(k + 1);
    const double l0_next = l0[k + 1];  // after the second pivot's row swap
    // The pivot columns are read from the aligned vector holding row k + 2 on: their entries
    // above it (U's and row k + 1's multiplier) are set aside as zeros meanwhile.
    const int start = (k + 2) / kLanes * kLanes;
    double kept[2][kLanes];
    for (int i = start; i < k + 2; ++i) {
      kept[0][i - start] = l0[i];
      kept[1][i - start] = l1[i];
    }
    // A separate loop: fused with the one above (with std::exchange), GCC 12's -O2 and -O3
    // builds read column k + 1's entries as zeros (wrong factors from n = 2 on; -O1 right).
    // Not pinned down; SmallLu.SolvesAndDeterminantsMatchEigen catches it.
    for (int i = start; i < k + 2; ++i) {
      l0[i] = 0.0;
      l1[i] = 0.0;
    }
    // Rows from `start` to the padding's end of column c, less the two pivots' updates.
    const auto update = [&](double* c, double f0, double f1, int b) {
      Quad cv, a0, a1;
      std::memcpy(&cv, c + b, sizeof cv);
      std::memcpy(&a0, l0 + b, sizeof a0);
      std::memcpy(&a1, l1 + b, sizeof a1);
      cv = (cv - f0 * a0) - f1 * a1;
      std::memcpy(c + b, &cv, sizeof cv);
    };
    int j = k + 2;
    for (; j + 1 < n; j += 2) {
      double* c = column(j);
      double* d = column(j + 1);
      const double f0 = c[k], g0 = d[k];
      const double f1 = c[k + 1] - f0 * l0_next, g1 = d[k + 1] - g0 * l0_next;
      c[k + 1] = f1;
      d[k + 1] = g1;
      for (int b = start; b < ld; b += kLanes) {
        update(c, f0, f1, b);
        update(d, g0, g1, b);
      }
    }
    if (j < n) {
      double* c = column(j);
      const double f0 = c[k];
      const double f1 = c[k + 1] - f0 * l0_next;
      c[k + 1] = f1;
      for (int b = start; b < ld; b += kLanes) update(c, f0, f1, b);
    }
    for (int i = start; i < k + 2; ++i) {
      l0[i] = kept[0][i - start];
      l1[i] = kept[1][i - start];
    }
  }
  return k == n || pivot_and_scale(k);  // the last pivot, when n is odd: nothing after it
}

__attribute__((target_clones("avx2", "default"))) void SmallLu::solve(const Vector& b,
                                                                       Vector* x) const {
  const int n = rows(), ld = ld_;
  // Worked in the padded scratch (zeros below row n, as in the factors' columns): the forward
  // sweeps then run in whole vectors to the padding's end, without a scalar remainder (2.8 %
  // of the benchmark curve's instructions had gone to it).
  double* __restrict y = AlignUp(scratch_.data());
  std::memcpy(y, b.data(), sizeof(double) * static_cast<size_t>(n));
  std::fill(y + n, y + ld, 0.0);
  for (const int k : swapped_) std::swap(y[k], y[pivot_[static_cast<size_t>(k)]]);
  const double* __restrict m = Factors();
  const double* __restrict inverse_diagonal = inverse_diagonal_.data();
  const auto column = [&](int j) { return m + static_cast<ptrdiff_t>(j) * ld; };
  // L y = P b, then U x = y, by columns (axpy down each column), four columns per sweep: a
  // column at a time, each sweep waited on the last one's store of the next entry, and at
  // these sizes the solves were bound by that latency. The four entries are solved first,
  // then their updates go down the rest in one sweep, subtracted in the same order as one
  // column at a time, so the results are the same to the bit. No division on the chain.
  // Each sweep covers whole aligned vectors of the columns: from row j + 4 down (j a multiple
  // of four), and up from row 0 to a multiple of four (the columns at the bottom that do not
  // fit four to a sweep go first, one at a time).
  // Rows [from, to) less a0 c0 + ... + a3 c3, in that order, where c(k+1) = ck + step; from
  // and to are multiples of four.
  const auto sweep = [&](int from, int to, const double* c0, ptrdiff_t step, double a0,
                         double a1, double a2, double a3) {
    const double *c1 = c0 + step, *c2 = c1 + step, *c3 = c2 + step;
    for (int i = from; i < to; i += kLanes) {
      Quad v, w0, w1, w2, w3;
      std::memcpy(&v, y + i, sizeof v);
      std::memcpy(&w0, c0 + i, sizeof w0);
      std::memcpy(&w1, c1 + i, sizeof w1);
      std::memcpy(&w2, c2 + i, sizeof w2);
      std::memcpy(&w3, c3 + i, sizeof w3);
      v = (((v - a0 * w0) - a1 * w1) - a2 * w2) - a3 * w3;
      std::memcpy(y + i, &v, sizeof v);
    }
  };
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    const double *c0 = column(j), *c1 = c0 + ld, *c2 = c1 + ld;
    const double a0 = y[j];
    const double a1 = y[j + 1] - a0 * c0[j + 1];
    const double a2 = (y[j + 2] - a0 * c0[j + 2]) - a1 * c1[j + 2];
    const double a3 = ((y[j + 3] - a0 * c0[j + 3]) - a1 * c1[j + 3]) - a2 * c2[j + 3];
    y[j + 1] = a1;
    y[j + 2] = a2;
    y[j + 3] = a3;
    // A null vector's right-hand side is a unit vector: its leading entries stay zero.
    if (a0 == 0.0 && a1 == 0.0 && a2 == 0.0 && a3 == 0.0) continue;
    sweep(j + 4, ld, c0, ld, a0, a1, a2, a3);
  }
  for (; j < n; ++j) {
    const double* col = column(j);
    const double yj = y[j];
    if (yj == 0.0) continue;
    for (int i = j + 1; i < n; ++i) y[i] -= yj * col[i];
  }
  for (j = n - 1; j >= 0 && j % kLanes != kLanes - 1; --j) {
    const double* col = column(j);
    const double yj = y[j] * inverse_diagonal[j];
    y[j] = yj;
    for (int i = 0; i < j; ++i) y[i] -= yj * col[i];
  }
  for (; j >= 3; j -= 4) {
    const double *c0 = column(j), *c1 = c0 - ld, *c2 = c1 - ld;
    const double a0 = y[j] * inverse_diagonal[j];
    const double a1 = (y[j - 1] - a0 * c0[j - 1]) * inverse_diagonal[j - 1];
    const double a2 = ((y[j - 2] - a0 * c0[j - 2]) - a1 * c1[j - 2]) * inverse_diagonal[j - 2];
    const double a3 =
        (((y[j - 3] - a0 * c0[j - 3]) - a1 * c1[j - 3]) - a2 * c2[j - 3]) * inverse_diagonal[j - 3];
    y[j] = a0;
    y[j - 1] = a1;
    y[j - 2] = a2;
    y[j - 3] = a3;
    sweep(0, j - 3, c0, -ld, a0, a1, a2, a3);
  }
  if (x != &b) x->resize(n);  // sized once: no allocation after the first solve
  std::memcpy(x->data(), y, sizeof(double) * static_cast<size_t>(n));
}

int SmallLu::Sign(double* log_abs) const {
  const int n = rows();
  const double* m = Factors();
  int sign = swapped_.size() % 2 == 0 ? 1 : -1;
  double log_sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double d = m[static_cast<ptrdiff_t>(i) * ld_ + i];
    if (!(d != 0.0)) return 0;
    if (d < 0.0) sign = -sign;
    if (log_abs != nullptr) log_sum += std::log(std::abs(d));
  }
  if (log_abs != nullptr) *log_abs = log_sum;
  return sign;
}

}  // namespace hertzcont
