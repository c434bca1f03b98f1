#include "hertzcont/core/small_lu.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

namespace hertzcont {
namespace {

// Against Eigen's PartialPivLU, an independent implementation: the solution's backward error
// and the determinant. Tolerances: a backward-stable LU solves to a residual of a few n eps
// |a| |x|; the random matrices are well conditioned (diagonally shifted).
TEST(SmallLu, SolvesAndDeterminantsMatchEigen) {
  std::srand(7);
  // Every remainder modulo 4 (the solves take four columns per sweep) and both parities (the
  // factorisation two pivots per pass).
  for (int n : {1, 2, 3, 4, 5, 6, 7, 8, 9, 14, 26, 40, 41, 43, 64}) {
    const Matrix a = Matrix::Random(n, n) + 0.5 * std::sqrt(n) * Matrix::Identity(n, n);
    const Vector b = Vector::Random(n);
    SmallLu lu;
    ASSERT_TRUE(lu.compute(a)) << n;
    Vector x;
    lu.solve(b, &x);
    const double scale = a.cwiseAbs().maxCoeff() * x.lpNorm<Eigen::Infinity>();
    EXPECT_LE((a * x - b).lpNorm<Eigen::Infinity>(), 10.0 * n * 2.2e-16 * scale) << n;
    // Unit right-hand sides (null vectors of bordered systems), whose leading zeros the
    // forward substitution skips.
    for (const int k : {0, n - 1}) {
      Vector e = Vector::Unit(n, k), z;
      lu.solve(e, &z);
      const double z_scale = a.cwiseAbs().maxCoeff() * z.lpNorm<Eigen::Infinity>();
      EXPECT_LE((a * z - e).lpNorm<Eigen::Infinity>(), 10.0 * n * 2.2e-16 * z_scale) << n;
    }
    const double det = Eigen::PartialPivLU<Matrix>(a).determinant();
    double log_abs = 0.0;
    const int sign = lu.Sign(&log_abs);
    EXPECT_EQ(sign, det > 0.0 ? 1 : -1) << n;
    EXPECT_NEAR(log_abs, std::log(std::abs(det)), 1e-12 * (1.0 + std::abs(log_abs))) << n;
    // Solving in place gives the same.
    Vector y = b;
    lu.solve(y, &y);
    EXPECT_EQ((x - y).lpNorm<Eigen::Infinity>(), 0.0) << n;
  }
}

// One object reused across sizes factors as fresh ones: its buffer's layout (columns padded to
// whole four-double vectors) changes with the size.
TEST(SmallLu, ReusedAcrossSizesFactorsAsAFreshOne) {
  std::srand(11);
  SmallLu reused;
  for (int n : {5, 17, 5, 3}) {
    const Matrix a = Matrix::Random(n, n) + n * Matrix::Identity(n, n);
    SmallLu fresh;
    ASSERT_TRUE(fresh.compute(a));
    ASSERT_TRUE(reused.compute(a));
    EXPECT_EQ(reused.rows(), n);
    const Vector b = Vector::Random(n);
    Vector x, y;
    fresh.solve(b, &x);
    reused.solve(b, &y);
    EXPECT_EQ((x - y).lpNorm<Eigen::Infinity>(), 0.0) << n;
  }
}

// The bordered entry point copies [a c; r^T] straight into the padded buffer: the same
// factors as the assembled matrix's, to the bit, at every remainder modulo 4 of the bordered
// size (the padding rows lie next to the border row), reused across sizes; and it solves the
// bordered system to a backward error of a few n eps, as above. Sign without the logarithm
// gives the same sign.
TEST(SmallLu, BorderedEntryFactorsTheAssembledMatrix) {
  std::srand(13);
  SmallLu bordered;
  for (int n : {1, 2, 3, 4, 7, 13, 16, 38, 39, 40, 5}) {
    const Matrix a = Matrix::Random(n, n) + 0.5 * std::sqrt(n) * Matrix::Identity(n, n);
    const Vector c = Vector::Random(n), r = Vector::Random(n + 1);
    Matrix m(n + 1, n + 1);
    m << a, c, r.transpose();
    SmallLu assembled;
    ASSERT_TRUE(assembled.compute(m)) << n;
    ASSERT_TRUE(bordered.ComputeBordered(a, c, r)) << n;
    EXPECT_EQ(bordered.rows(), n + 1);
    const Vector b = Vector::Random(n + 1);
    Vector x, y;
    assembled.solve(b, &x);
    bordered.solve(b, &y);
    EXPECT_EQ((x - y).lpNorm<Eigen::Infinity>(), 0.0) << n;
    const double scale = m.cwiseAbs().maxCoeff() * y.lpNorm<Eigen::Infinity>();
    EXPECT_LE((m * y - b).lpNorm<Eigen::Infinity>(), 10.0 * (n + 1) * 2.2e-16 * scale) << n;
    double log_a = 0.0, log_b = 0.0;
    EXPECT_EQ(bordered.Sign(&log_b), assembled.Sign(&log_a)) << n;
    EXPECT_EQ(log_a, log_b) << n;
    EXPECT_EQ(bordered.Sign(nullptr), Eigen::PartialPivLU<Matrix>(m).determinant() > 0.0 ? 1 : -1)
        << n;
  }
}

// A zero leading entry needs the row swap; the swap count sets the determinant's sign.
TEST(SmallLu, PivotsAndCountsSwaps) {
  Matrix a(3, 3);
  a << 0, 1, 0,
       1, 0, 0,
       0, 0, 2;  // det = -2
  SmallLu lu;
  ASSERT_TRUE(lu.compute(a));
  double log_abs = 0.0;
  EXPECT_EQ(lu.Sign(&log_abs), -1);
  EXPECT_NEAR(log_abs, std::log(2.0), 1e-15);
  Vector x;
  lu.solve(Vector::Ones(3), &x);
  EXPECT_EQ(x, Vector((Vector(3) << 1, 1, 0.5).finished()));
}

TEST(SmallLu, RefusesSingularAndNonFiniteMatrices) {
  Matrix a = Matrix::Ones(4, 4);
  SmallLu lu;
  EXPECT_FALSE(lu.compute(a));
  a = Matrix::Identity(4, 4);
  a(2, 2) = NAN;
  EXPECT_FALSE(lu.compute(a));
}

}  // namespace
}  // namespace hertzcont
