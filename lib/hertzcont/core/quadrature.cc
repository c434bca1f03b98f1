#include "hertzcont/core/quadrature.h"

#include <Eigen/LU>
#include <cmath>
#include <numbers>
#include <string>

#include "hertzcont/core/check.h"
#include "hertzcont/core/types.h"

namespace hertzcont {

QuadratureRule GaussLegendre(int n) {
  std::string why;
  RequireArgument(CheckField(n >= 1 && n <= 256, "n", n, "lie in [1, 256]", &why), why);
  QuadratureRule rule;
  rule.nodes.resize(static_cast<size_t>(n));
  rule.weights.resize(static_cast<size_t>(n));
  // Newton on P_n from the asymptotic estimate of each root, P_n and P_n' by the three-term
  // recurrence; roots symmetric about 0, so only the upper half is iterated.
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
    double derivative = 1.0;
    for (int iteration = 0; iteration < 100; ++iteration) {
      double p = 1.0, p_before = 0.0;
      for (int k = 1; k <= n; ++k) {
        const double p_next = ((2.0 * k - 1.0) * x * p - (k - 1.0) * p_before) / k;
        p_before = p;
        p = p_next;
      }
      derivative = n * (x * p - p_before) / (x * x - 1.0);
      const double step = p / derivative;
      x -= step;
      if (std::abs(step) <= 1e-16) break;
    }
    const double weight = 2.0 / ((1.0 - x * x) * derivative * derivative);
    rule.nodes[static_cast<size_t>(n - 1 - i)] = x;
    rule.nodes[static_cast<size_t>(i)] = -x;
    rule.weights[static_cast<size_t>(n - 1 - i)] = weight;
    rule.weights[static_cast<size_t>(i)] = weight;
  }
  if (n % 2 == 1) rule.nodes[static_cast<size_t>(n / 2)] = 0.0;
  return rule;
}

void AppendMappedPanels(const QuadratureRule& rule, double a, double b, int panels,
                        std::vector<double>* x, std::vector<double>* w) {
  const double width = (b - a) / panels;
  for (int p = 0; p < panels; ++p) {
    const double start = a + p * width;
    for (size_t i = 0; i < rule.nodes.size(); ++i) {
      const double t = rule.nodes[i];
      const double s = 0.5 * t * (3.0 - t * t);
      const double slope = 1.5 * (1.0 - t * t);
      x->push_back(start + 0.5 * width * (s + 1.0));
      w->push_back(0.5 * width * slope * rule.weights[i]);
    }
  }
}

std::vector<double> GregoryEndWeights(int r) {
  std::string why;
  RequireArgument(CheckField(r >= 1 && r <= 12, "r", r, "lie in [1, 12]", &why), why);
  // Euler-Maclaurin: the trapezoidal rule on [0, M] errs by sum_k B_2k / (2k)! (q^(2k-1)(M) -
  // q^(2k-1)(0)). The left end's corrections d_j (e_0 = 1/2 + d_0, e_j = 1 + d_j) cancel its
  // part for q(x) = x^p, p < r: sum_j d_j j^p = B_(p+1) / (p+1) for odd p, 0 for even p.
  constexpr double kBernoulli[] = {1.0 / 6.0,   -1.0 / 30.0, 1.0 / 42.0,
                                   -1.0 / 30.0, 5.0 / 66.0,  -691.0 / 2730.0};  // B_2 .. B_12
  Matrix system(r, r);
  Vector rhs(r);
  for (int p = 0; p < r; ++p) {
    rhs[p] = p % 2 == 1 ? kBernoulli[(p - 1) / 2] / (p + 1) : 0.0;
    for (int j = 0; j < r; ++j) system(p, j) = p == 0 ? 1.0 : std::pow(j, p);
  }
  const Vector d = system.fullPivLu().solve(rhs);
  std::vector<double> weights(static_cast<size_t>(r));
  for (int j = 0; j < r; ++j) weights[static_cast<size_t>(j)] = (j == 0 ? 0.5 : 1.0) + d[j];
  return weights;
}

}  // namespace hertzcont
