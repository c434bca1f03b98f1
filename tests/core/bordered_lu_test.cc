#include "hertzcont/core/bordered_lu.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdlib>

namespace hertzcont {
namespace {

// The assembled bordered matrix [a column; row^T].
Matrix Assembled(const Matrix& a, const Vector& column, const Vector& row) {
  const Eigen::Index n = a.rows();
  Matrix m(n + 1, n + 1);
  m.topLeftCorner(n, n) = a;
  m.topRightCorner(n, 1) = column;
  m.row(n) = row.transpose();
  return m;
}

// Each path against Eigen's dense LU of the assembled matrix, an independent factorisation:
// the solution's backward error (a few n eps |M| |x| for a backward-stable LU; the matrices
// are diagonally shifted, well conditioned) and the determinant's sign and log-magnitude.
void ExpectSolvesAndDeterminant(const BorderedLu& lu, const Matrix& m, const char* path) {
  const Eigen::Index size = m.rows();
  const Vector b = Vector::Random(size);
  Vector x(size);
  lu.solve(b, &x);
  const double scale = m.cwiseAbs().maxCoeff() * x.lpNorm<Eigen::Infinity>();
  EXPECT_LE((m * x - b).lpNorm<Eigen::Infinity>(),
            20.0 * static_cast<double>(size) * 2.2e-16 * scale)
      << path;
  const double det = Eigen::PartialPivLU<Matrix>(m).determinant();
  double log_abs = 0.0;
  EXPECT_EQ(lu.Sign(&log_abs), det > 0.0 ? 1 : -1) << path;
  EXPECT_NEAR(log_abs, std::log(std::abs(det)), 1e-10 * (1.0 + std::abs(log_abs))) << path;
  EXPECT_EQ(lu.Sign(nullptr), det > 0.0 ? 1 : -1) << path;
}

TEST(BorderedLu, EachPathSolvesTheAssembledSystem) {
  std::srand(11);
  for (const int n : {9, 63, 80}) {  // SmallLu up to 64 rows in all, Eigen's LU above
    const Matrix a = Matrix::Random(n, n) + std::sqrt(n) * Matrix::Identity(n, n);
    const Vector column = Vector::Random(n), row = Vector::Random(n + 1);
    BorderedLu lu;
    lu.Reserve(n + 1);
    Matrix bordered;
    ASSERT_TRUE(lu.ComputeBordered(a, column, row, &bordered, /*coupled=*/-1)) << n;
    EXPECT_FALSE(lu.approximate());
    ExpectSolvesAndDeterminant(lu, Assembled(a, column, row), n <= 63 ? "small" : "dense");
  }
  // Sparse: a banded system above the threshold.
  const int n = 120;
  Matrix a = Matrix::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    a(i, i) = 4.0 + 0.01 * i;
    if (i > 0) a(i, i - 1) = -1.0;
    if (i + 1 < n) a(i, i + 1) = -1.3;
  }
  const Vector column = Vector::Random(n), row = Vector::Random(n + 1);
  BorderedLu lu;
  lu.SetSparse(100, 0.15);
  Matrix bordered;
  ASSERT_TRUE(lu.ComputeBordered(a, column, row, &bordered, -1));
  ExpectSolvesAndDeterminant(lu, Assembled(a, column, row), "sparse");
}

TEST(BorderedLu, TheDecoupledFactorisationIsExactWhereTheBlocksCoupleToNothingElse) {
  // Rows from `core` on coupling only to their own 2 x 2 block and the lambda column (as
  // harmonic balance's high harmonics nearly do): the Schur complement's solve and
  // determinant are then those of the whole matrix, whatever the core's rows hold.
  std::srand(5);
  const int core = 9, n = core + 2 * 7;
  Matrix a = Matrix::Random(n, n) + std::sqrt(n) * Matrix::Identity(n, n);
  for (int r = core; r < n; ++r) {
    const int block = core + 2 * ((r - core) / 2);
    for (int c = 0; c < n; ++c) {
      if (c != block && c != block + 1) a(r, c) = 0.0;
    }
  }
  a(core, core) = -a(core, core);  // a block of negative determinant: the sign's bookkeeping
  const Vector column = Vector::Random(n), row = Vector::Random(n + 1);
  BorderedLu lu;
  Matrix bordered;
  ASSERT_TRUE(lu.ComputeBordered(a, column, row, &bordered, core));
  EXPECT_TRUE(lu.approximate());
  ExpectSolvesAndDeterminant(lu, Assembled(a, column, row), "decoupled");
  // With the blocks' rows coupled to the core it is an approximation, off by about that
  // coupling, which the continuation refines.
  Matrix coupled = a;
  coupled.block(core, 0, n - core, core).setConstant(1e-3);
  ASSERT_TRUE(lu.ComputeBordered(coupled, column, row, &bordered, core));
  const Matrix m = Assembled(coupled, column, row);
  const Vector b = Vector::Random(n + 1);
  Vector x(n + 1);
  lu.solve(b, &x);
  const double error = (m * x - b).lpNorm<Eigen::Infinity>();
  EXPECT_GT(error, 1e-8);
  EXPECT_LT(error, 1e-1);
  // A core that covers every unknown, or one too large for the small path, leaves the whole
  // matrix to the exact paths.
  ASSERT_TRUE(lu.ComputeBordered(a, column, row, &bordered, n));
  EXPECT_FALSE(lu.approximate());
  const int big = 80, big_core = 66;
  const Matrix large = Matrix::Random(big, big) + std::sqrt(big) * Matrix::Identity(big, big);
  const Vector large_column = Vector::Random(big), large_row = Vector::Random(big + 1);
  ASSERT_TRUE(lu.ComputeBordered(large, large_column, large_row, &bordered, big_core));
  EXPECT_FALSE(lu.approximate());
  ExpectSolvesAndDeterminant(lu, Assembled(large, large_column, large_row), "large core");
}

}  // namespace
}  // namespace hertzcont
