#include "hertzcont/analytic/multiple_scales.h"

#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/Polynomials>

#include "hertzcont/core/check.h"
#include "hertzcont/core/types.h"

namespace hertzcont {
namespace {

constexpr double kKappa = kBackboneKappa;

// Real roots of the polynomial with coefficients in increasing powers.
std::vector<double> RealRoots(const Vector& coefficients) {
  Eigen::PolynomialSolver<double, Eigen::Dynamic> solver;
  solver.compute(coefficients);
  std::vector<double> roots;
  const double scale = solver.roots().cwiseAbs().maxCoeff();
  for (const auto& root : solver.roots()) {
    if (std::abs(root.imag()) <= 1e-7 * std::max(1.0, scale)) roots.push_back(root.real());
  }
  return roots;
}

}  // namespace

double MultipleScalesFree::Eta(double tau) const {
  const double phase = omega0 * tau;
  return mean + h1 * std::cos(phase) + h2 * std::cos(2.0 * phase);
}

MultipleScalesFree FreeMultipleScales(double alpha) {
  std::string why;
  RequireArgument(CheckField(alpha > 0.0 && alpha <= 1.5, "alpha", alpha, "lie in (0, 1.5]",
                             &why),
                  why);
  const double a2 = alpha * alpha;
  const double a3 = a2 * alpha;
  MultipleScalesFree r;
  r.alpha = alpha;
  r.omega0 = 1.0 - a2 / 54.0;
  r.eta_max = alpha - a2 / 9.0 + a3 / 81.0;
  r.mean = -(a2 / 12.0 - a3 / 108.0);
  r.h1 = -(alpha - a2 / 18.0 + a3 / 162.0);
  r.h2 = a2 / 36.0 - a3 / 324.0;
  return r;
}

ForcedMultipleScales::ForcedMultipleScales(double sigma, double zeta)
    : sigma_(sigma), zeta_(zeta) {
  std::string why;
  RequireArgument(CheckField(std::isfinite(sigma) && sigma > 0.0, "sigma", sigma, "be > 0", &why),
                  why);
  RequireArgument(CheckField(std::isfinite(zeta) && zeta > 0.0, "zeta", zeta, "be > 0", &why),
                  why);
}

double ForcedMultipleScales::Residual(double omega, double amplitude) const {
  const double s = amplitude * amplitude;
  const double detuning = omega - 1.0 - kKappa * s;
  return s * (zeta_ * zeta_ + detuning * detuning) - 0.25 * sigma_ * sigma_;
}

MultipleScalesState ForcedMultipleScales::State(double omega, double amplitude) const {
  return MultipleScalesState{omega, amplitude, amplitude - amplitude * amplitude / 18.0,
                             -amplitude - amplitude * amplitude / 18.0};
}

std::vector<MultipleScalesState> ForcedMultipleScales::StatesAt(double omega) const {
  // s = a^2 solves kappa^2 s^3 - 2 kappa D s^2 + (D^2 + zeta^2) s - F^2 = 0, D = omega - 1.
  const double d = omega - 1.0;
  const double f2 = 0.25 * sigma_ * sigma_;
  Vector c(4);
  c << -f2, d * d + zeta_ * zeta_, -2.0 * kKappa * d, kKappa * kKappa;
  std::vector<MultipleScalesState> states;
  for (double s : RealRoots(c)) {
    if (s <= 0.0) continue;
    for (int i = 0; i < 3; ++i) {  // polish: the companion-matrix roots carry ~1e-12 errors
      const double g = ((c[3] * s + c[2]) * s + c[1]) * s + c[0];
      const double dg = (3.0 * c[3] * s + 2.0 * c[2]) * s + c[1];
      if (dg != 0.0) s -= g / dg;
    }
    states.push_back(State(omega, std::sqrt(s)));
  }
  std::sort(states.begin(), states.end(),
            [](const auto& x, const auto& y) { return x.amplitude < y.amplitude; });
  return states;
}

std::vector<double> ForcedMultipleScales::FrequenciesAt(double amplitude) const {
  const double radicand = 0.25 * sigma_ * sigma_ / (amplitude * amplitude) - zeta_ * zeta_;
  if (amplitude <= 0.0 || radicand < 0.0) return {};
  const double backbone = 1.0 + kKappa * amplitude * amplitude;
  return {backbone - std::sqrt(radicand), backbone + std::sqrt(radicand)};
}

double ForcedMultipleScales::CuspSigma(double zeta) {
  return 2.0 * std::sqrt(8.0 * zeta * zeta * zeta / (3.0 * std::sqrt(3.0) * std::abs(kKappa)));
}

double ForcedMultipleScales::CuspZeta(double sigma) {
  // sigma^2 / 4 = 8 zeta^3 / (3 sqrt(3) |kappa|).
  return std::cbrt(sigma * sigma * 3.0 * std::sqrt(3.0) * std::abs(kKappa) / 32.0);
}

double ForcedMultipleScales::CuspOmega(double zeta) { return 1.0 - std::sqrt(3.0) * zeta; }

std::vector<MultipleScalesFold> ForcedMultipleScales::Folds() const {
  // Folds are the detunings D where the cubic in s has a double root: its discriminant,
  // divided by kappa^2, is the quartic below (docs/theory.md).
  const double z2 = zeta_ * zeta_;
  const double f2 = 0.25 * sigma_ * sigma_;
  Vector c(5);
  c << -4.0 * z2 * z2 * z2 - 27.0 * kKappa * kKappa * f2 * f2, 36.0 * kKappa * f2 * z2,
      -8.0 * z2 * z2, 4.0 * kKappa * f2, -4.0 * z2;
  std::vector<MultipleScalesFold> folds;
  for (double d : RealRoots(c)) {
    const double root = d * d - 3.0 * z2;
    if (root < 0.0) continue;
    // The double root s of the cubic at this D is one of (2D +- sqrt(D^2 - 3 zeta^2))/(3 kappa).
    double best_s = -1.0;
    double best_residual = INFINITY;
    for (double sign : {-1.0, 1.0}) {
      const double s = (2.0 * d + sign * std::sqrt(root)) / (3.0 * kKappa);
      if (s <= 0.0) continue;
      const double y = d - kKappa * s;
      const double residual = std::abs(s * (z2 + y * y) - f2);
      if (residual < best_residual) {
        best_residual = residual;
        best_s = s;
      }
    }
    if (best_s <= 0.0) continue;
    // Newton on {s (z2 + y^2) = f2, z2 + y^2 - 2 kappa s y = 0}, y = D - kappa s.
    double s = best_s;
    for (int i = 0; i < 8; ++i) {
      const double y = d - kKappa * s;
      const double g1 = s * (z2 + y * y) - f2;
      const double g2 = z2 + y * y - 2.0 * kKappa * s * y;
      const double g1_d = 2.0 * s * y;
      const double g1_s = z2 + y * y - 2.0 * kKappa * s * y;
      const double g2_d = 2.0 * y - 2.0 * kKappa * s;
      const double g2_s = -2.0 * kKappa * y - 2.0 * kKappa * y + 2.0 * kKappa * kKappa * s;
      const double det = g1_d * g2_s - g1_s * g2_d;
      if (det == 0.0) break;
      d -= (g1 * g2_s - g1_s * g2) / det;
      s -= (g1_d * g2 - g1 * g2_d) / det;
    }
    if (std::abs(s * (z2 + std::pow(d - kKappa * s, 2)) - f2) > 1e-10 * f2) continue;
    folds.push_back(MultipleScalesFold{1.0 + d, std::sqrt(s), ""});
  }
  std::sort(folds.begin(), folds.end(),
            [](const auto& x, const auto& y) { return x.omega < y.omega; });
  if (folds.size() != 2) return {};
  folds[0].jump = "down";
  folds[1].jump = "up";
  return folds;
}

}  // namespace hertzcont
