#include "hertzcont/analytic/exact_backbone.h"

#include <cmath>
#include <numbers>

#include "hertzcont/core/check.h"

namespace hertzcont {
namespace {

// With p = sqrt(1 - 2 alpha/3) and q = sqrt(1 + 2 eta/3), the energy balance
// V(-alpha) - V(eta) = 0 reduces, after dividing out the trivial root q = p, to the quartic
// P(q) = 2 q^4 + 2p q^3 + 2p^2 q^2 + (2p^3 - 5) q + 2p^4 - 5p = 0 whose root q_b > 1 is
// the maximum. Factoring P(q) = (q - q_b) Q(q) turns the period integral into one with a
// bounded, smooth integrand in the angle theta (docs/theory.md): nothing cancels near the
// turning points.
struct Quartic {
  double c[5];  // increasing powers
  double operator()(double q) const {
    return (((c[4] * q + c[3]) * q + c[2]) * q + c[1]) * q + c[0];
  }
  double Derivative(double q) const {
    return ((4.0 * c[4] * q + 3.0 * c[3]) * q + 2.0 * c[2]) * q + c[1];
  }
};

Quartic EnergyQuartic(double p) {
  return Quartic{{2.0 * std::pow(p, 4) - 5.0 * p, 2.0 * std::pow(p, 3) - 5.0, 2.0 * p * p,
                  2.0 * p, 2.0}};
}

double MaximumRoot(const Quartic& quartic, double p) {
  double q = 2.0 - p;  // mirror of the minimum: exact as alpha -> 0
  for (int iteration = 0; iteration < 100; ++iteration) {
    const double step = quartic(q) / quartic.Derivative(q);
    q -= step;
    if (std::abs(step) <= 1e-16 * q) break;
  }
  return q;
}

}  // namespace

bool ExactBackboneOptions::IsValid(std::string* why) const {
  return CheckField(tolerance >= 1e-15 && tolerance < 1e-3, "tolerance", tolerance,
                    "lie in [1e-15, 1e-3)", why) &&
         CheckField(max_nodes >= 8, "max_nodes", max_nodes, "be >= 8", why);
}

double BackboneEnergy(double alpha) {
  const double u = 1.0 - 2.0 * alpha / 3.0;
  return 0.6 * u * u * std::sqrt(u) + alpha;
}

BackbonePoint ExactBackbone(double alpha, const ExactBackboneOptions& options) {
  std::string why;
  RequireArgument(CheckField(alpha > 0.0 && alpha <= 1.5, "alpha", alpha,
                             "lie in (0, 1.5] (contact is lost beyond 1.5)", &why),
                  why);
  RequireValid(options, "ExactBackboneOptions");

  const double p = std::sqrt(1.0 - 2.0 * alpha / 3.0);
  const Quartic quartic = EnergyQuartic(p);
  const double q_b = MaximumRoot(quartic, p);
  // Synthetic division of P by (q - q_b).
  const double d3 = quartic.c[4];
  const double d2 = quartic.c[3] + q_b * d3;
  const double d1 = quartic.c[2] + q_b * d2;
  const double d0 = quartic.c[1] + q_b * d1;

  BackbonePoint point;
  point.alpha = alpha;
  point.eta_max = 1.5 * (q_b * q_b - 1.0);
  const double half = 0.5 * (point.eta_max + alpha);
  // eta = -alpha + 2 half sin^2(theta/2), so q^2 = p^2 + 4/3 half sin^2(theta/2) without
  // cancellation near the minimum.
  const auto integrand = [&](double theta) {
    const double s = std::sin(0.5 * theta);
    const double q = std::sqrt(p * p + 4.0 / 3.0 * half * s * s);
    const double cubic = ((d3 * q + d2) * q + d1) * q + d0;
    return std::sqrt(3.75 * (p + q) * (q_b + q) / cubic);
  };
  // The integrand is bounded and smooth on [0, pi] but, as alpha -> 3/2, q = sqrt(p^2 + ...) has
  // complex singularities close to theta = 0 (the u^{5/2} branch point of the potential at
  // contact loss). Tanh-sinh quadrature clusters nodes double-exponentially at the ends and
  // converges fast in either case; each level halves the step and reuses the previous nodes.
  const double half_pi = 0.5 * std::numbers::pi;
  const auto node = [&](double t, double* weight) {
    const double y = half_pi * std::sinh(t);
    const double e = std::exp(-2.0 * std::abs(y));
    const double complement = 2.0 * e / (1.0 + e);          // 1 - tanh|y|, accurate
    const double cosh_y = 0.5 * (std::exp(std::abs(y)) + std::exp(-std::abs(y)));
    *weight = half_pi * half_pi * std::cosh(t) / (cosh_y * cosh_y);  // d theta / d t
    return t < 0.0 ? half_pi * complement : std::numbers::pi - half_pi * complement;
  };
  const double t_max = 4.0;  // beyond it the weights are below 1e-40
  double step = 0.5;
  double sum = 0.0;
  int nodes = 0;
  for (int k = 0; k <= 16; ++k) {
    double w;
    const double theta = node(-t_max + k * step, &w);
    if (theta > 0.0 && theta < std::numbers::pi) sum += w * integrand(theta);
    ++nodes;
  }
  double period = 2.0 * step * sum;
  for (int level = 0; nodes < options.max_nodes; ++level) {
    step *= 0.5;
    const int intervals = static_cast<int>(std::lround(2.0 * t_max / step));
    for (int k = 1; k < intervals; k += 2) {  // the new nodes only: odd multiples of step
      double w;
      const double theta = node(-t_max + k * step, &w);
      if (theta > 0.0 && theta < std::numbers::pi) sum += w * integrand(theta);
      ++nodes;
    }
    const double refined = 2.0 * step * sum;
    const bool settled = std::abs(refined - period) <= options.tolerance * refined;
    period = refined;
    if (settled && level >= 1) {
      point.converged = true;
      break;
    }
  }
  point.period = period;
  point.nodes = nodes;
  point.omega0 = 2.0 * std::numbers::pi / point.period;
  return point;
}

}  // namespace hertzcont
