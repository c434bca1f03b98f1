#include "hertzcont/core/quadrature.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace hertzcont {
namespace {

double Integrate(const std::vector<double>& x, const std::vector<double>& w, double (*f)(double)) {
  double sum = 0.0;
  for (size_t i = 0; i < x.size(); ++i) sum += w[i] * f(x[i]);
  return sum;
}

TEST(GaussLegendre, IntegratesPolynomialsUpToDegreeTwoNMinusOneExactly) {
  for (int n = 1; n <= 24; ++n) {
    const QuadratureRule rule = GaussLegendre(n);
    ASSERT_EQ(rule.nodes.size(), static_cast<size_t>(n));
    for (int degree = 0; degree <= 2 * n - 1; ++degree) {
      double sum = 0.0;
      for (int i = 0; i < n; ++i) sum += rule.weights[i] * std::pow(rule.nodes[i], degree);
      const double exact = degree % 2 == 1 ? 0.0 : 2.0 / (degree + 1);
      EXPECT_NEAR(sum, exact, 4e-15) << "n = " << n << ", degree " << degree;
    }
    // Degree 2n is the first the rule misses, by the remainder's closed form
    // 2^(2n+1) (n!)^4 / ((2n+1) ((2n)!)^2) (the n-point rule's error for x^(2n)).
    if (n > 12) continue;  // below that the remainder stands well above rounding
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += rule.weights[i] * std::pow(rule.nodes[i], 2 * n);
    const double remainder = std::exp((2 * n + 1) * std::log(2.0) + 4 * std::lgamma(n + 1.0) -
                                      std::log(2.0 * n + 1.0) - 2 * std::lgamma(2 * n + 1.0));
    EXPECT_NEAR((2.0 / (2 * n + 1) - sum) / remainder, 1.0, 1e-6) << "n = " << n;
  }
}

TEST(GaussLegendre, NodesAreSymmetricAndAscending) {
  const QuadratureRule rule = GaussLegendre(33);
  for (size_t i = 0; i + 1 < rule.nodes.size(); ++i) EXPECT_LT(rule.nodes[i], rule.nodes[i + 1]);
  for (size_t i = 0; i < rule.nodes.size(); ++i) {
    EXPECT_NEAR(rule.nodes[i], -rule.nodes[rule.nodes.size() - 1 - i], 1e-15);
    EXPECT_GT(rule.weights[i], 0.0);
  }
}

TEST(GaussLegendre, RejectsSizesOutsideItsRange) {
  EXPECT_THROW(GaussLegendre(0), std::invalid_argument);
  EXPECT_THROW(GaussLegendre(257), std::invalid_argument);
}

// The contact load's ends: (x - a)^(3/2) at impact. Plain Gauss-Legendre converges like
// n^-5 there; the mapped panels as for a smooth integrand.
TEST(MappedPanels, IntegrateAnEndSingularityToRounding) {
  const auto power = [](double x) { return x * std::sqrt(x); };
  for (const int n : {8, 10, 12}) {
    std::vector<double> x, w;
    AppendMappedPanels(GaussLegendre(n), 0.0, 1.0, 1, &x, &w);
    const double mapped = Integrate(x, w, power);
    const QuadratureRule plain = GaussLegendre(n);
    double unmapped = 0.0;
    for (int i = 0; i < n; ++i)
      unmapped += 0.5 * plain.weights[i] * power(0.5 * (plain.nodes[i] + 1.0));
    EXPECT_NEAR(mapped, 0.4, 1e-10) << n;
    EXPECT_GT(std::abs(unmapped - 0.4), 1e-7) << n;  // what the map buys
  }
  // sqrt(1 - x) at the other end, and both ends at once.
  std::vector<double> x, w;
  AppendMappedPanels(GaussLegendre(12), 0.0, 1.0, 2, &x, &w);
  EXPECT_NEAR(Integrate(x, w, [](double t) { return std::sqrt(1.0 - t); }), 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(Integrate(x, w, [](double t) { return std::sqrt(t * (1.0 - t)); }),
              std::numbers::pi / 8.0, 1e-12);
}

TEST(MappedPanels, IntegrateAPeriodicFunctionOverPanels) {
  std::vector<double> x, w;
  AppendMappedPanels(GaussLegendre(10), 0.0, 2.0 * std::numbers::pi, 8, &x, &w);
  ASSERT_EQ(x.size(), 80u);
  EXPECT_NEAR(Integrate(x, w, [](double t) { return std::cos(5.0 * t) * std::cos(5.0 * t); }),
              std::numbers::pi, 1e-13);
  // Appending keeps what was there: a second interval.
  AppendMappedPanels(GaussLegendre(10), 2.0 * std::numbers::pi, 3.0 * std::numbers::pi, 4, &x, &w);
  EXPECT_NEAR(Integrate(x, w, [](double) { return 1.0; }), 3.0 * std::numbers::pi, 1e-13);
}

// r = 3 is the classical 3/8, 7/6, 23/24; every order integrates x^p, p < r, exactly on
// intervals of any length from 2r points, and misses x^r for even r (x^(r+1) for odd r).
TEST(GregoryEndWeights, AreTheClassicalOnesAndExactToTheirDegree) {
  const std::vector<double> three = GregoryEndWeights(3);
  ASSERT_EQ(three.size(), 3u);
  EXPECT_NEAR(three[0], 3.0 / 8.0, 1e-14);
  EXPECT_NEAR(three[1], 7.0 / 6.0, 1e-14);
  EXPECT_NEAR(three[2], 23.0 / 24.0, 1e-14);
  for (const int r : {2, 5, 8}) {  // 2r points: the ends' weights meet
    const std::vector<double> e = GregoryEndWeights(r);
    for (const int points : {2 * r, 2 * r + 3, 60}) {
      const int m = points - 1;
      const int missed = r % 2 == 0 ? r : r + 1;
      for (int p = 0; p <= missed; ++p) {
        double sum = 0.0;
        for (int j = 0; j <= m; ++j) {
          const int from_end = std::min(j, m - j);
          const double w = from_end < r ? e[static_cast<size_t>(from_end)] : 1.0;
          sum += w * std::pow(static_cast<double>(j) / m, p);
        }
        const double error = sum / m - 1.0 / (p + 1);
        if (p < missed) {
          EXPECT_NEAR(error, 0.0, 1e-12) << "r = " << r << ", points " << points << ", p " << p;
        } else if (points < 60) {  // on 60 points the miss is O(h^r) small: 7e-14 at r = 8
          EXPECT_GT(std::abs(error), 1e-12) << "r = " << r << ", points " << points;
        }
      }
    }
  }
  EXPECT_THROW(GregoryEndWeights(0), std::invalid_argument);
  EXPECT_THROW(GregoryEndWeights(13), std::invalid_argument);
}

}  // namespace
}  // namespace hertzcont
