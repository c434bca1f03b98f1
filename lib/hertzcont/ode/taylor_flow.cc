#include "hertzcont/ode/taylor_flow.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "hertzcont/core/check.h"

namespace hertzcont {
namespace {

constexpr int kMaxOrder = 30;
using Series = std::array<double, kMaxOrder + 1>;

double Horner(const Series& c, int order, double h) {
  double value = c[static_cast<size_t>(order)];
  for (int k = order - 1; k >= 0; --k) value = value * h + c[static_cast<size_t>(k)];
  return value;
}

// Coefficient k >= 1 of p = u^e, from u p' = e p u':
// k u_0 p_k = sum_{j=1..k} (e j - (k - j)) u_j p_{k-j}  (docs/theory.md §11).
double PowerTerm(const Series& u, const Series& p, double e, int k) {
  double sum = 0.0;
  for (int j = 1; j <= k; ++j) {
    sum += (e * j - (k - j)) * u[static_cast<size_t>(j)] * p[static_cast<size_t>(k - j)];
  }
  return sum / (k * u[0]);
}

// Derivative of the polynomial sum c_k h^k at h.
double HornerDerivative(const Series& c, int order, double h) {
  double value = order * c[static_cast<size_t>(order)];
  for (int k = order - 1; k >= 1; --k) value = value * h + k * c[static_cast<size_t>(k)];
  return value;
}

// A bound on the series' step from the base u = offset + slope q where it has a minimum in
// (0, h]. Near a minimum u ~ u_m + u''_m (t - t_m)^2 / 2, whose complex zeros (the power's
// branch points) lie sqrt(2 u_m / u''_m) off the real axis beside t_m. Only a weak part of
// the power is singular there (u^{3/2} ~ |t - t_m|^3 as u_m -> 0), so the series' last terms
// would not show the radius, and a step across t_m would continue the wrong branch
// (-(t - t_m)^3, and a stiffness of the wrong sign).
double MinimumBound(const PowerLawForce& law, const Series& q, const Series& v, int order, double h) {
  const auto rate = [&](double tau) { return law.slope * Horner(v, order, tau); };
  if (!(rate(0.0) <= 0.0 && rate(h) > 0.0)) return h;
  double lo = 0.0, hi = h;
  for (int i = 0; i < 60 && hi - lo > 1e-3 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (rate(mid) > 0.0 ? hi : lo) = mid;
  }
  const double t_m = 0.5 * (lo + hi);
  const double u_m = law.offset + law.slope * Horner(q, order, t_m);
  const double curvature = law.slope * HornerDerivative(v, order, t_m);
  if (!(curvature > 0.0)) return h;
  const double radius = u_m > 0.0 ? std::sqrt(t_m * t_m + 2.0 * u_m / curvature)
                                   : t_m - std::sqrt(-2.0 * u_m / curvature);
  // Half the radius: the terms beyond the last then shrink at least twofold each.
  return std::min(h, 0.5 * radius);
}

// True when the base u, small at the step's end, falls to zero within a few steps by its
// quadratic there: the series' radius would shrink geometrically towards that contact loss,
// one step at a time, while CVODE's root finding goes there at once. (Farther away the
// quadratic would also foresee zeros that a minimum above zero never reaches.)
bool ZeroAhead(const PowerLawForce& law, const Series& q, const Series& v, int order, double h) {
  const double u = law.offset + law.slope * Horner(q, order, h);
  if (!(u < 1e-2 * std::abs(law.offset))) return false;
  const double rate = law.slope * Horner(v, order, h);
  const double curvature = law.slope * HornerDerivative(v, order, h);
  if (!(rate < 0.0)) return false;
  const double discriminant = rate * rate - 2.0 * curvature * u;
  if (discriminant < 0.0) return false;  // a minimum above zero
  // The smaller positive root of u + rate s + curvature s^2 / 2, without cancellation.
  const double root = 2.0 * u / (-rate + std::sqrt(discriminant));
  return root < 8.0 * h;
}

}  // namespace

int TaylorOrder(double relative_tolerance) {
  const int order = static_cast<int>(std::ceil(-0.5 * std::log(relative_tolerance))) + 1;
  return std::clamp(order, 8, kMaxOrder);
}

VariationalResult TaylorVariational(const PowerLawForce& law, double mass,
                                    const HarmonicLoad& load, const Vector& x0, double t0,
                                    double t1, LoadSensitivity sensitivity,
                                    const Vector& unit_amplitude, const IntegratorOptions& options) {
  RequireArgument(x0.size() == 2 && load.mean.size() == 1 && load.amplitude.size() == 1 &&
                      mass > 0.0,
                  "TaylorVariational: one degree of freedom and a positive mass");
  VariationalResult result;
  result.t_end = t1;
  const int order = TaylorOrder(options.relative_tolerance);
  const int columns = sensitivity == LoadSensitivity::kOmegaAndScale ? 4 : 2;
  const double w = load.omega, a = load.amplitude[0], mean = load.mean[0];
  const double unit = sensitivity == LoadSensitivity::kOmegaAndScale ? unit_amplitude[0] : 0.0;
  const double inv_mass = 1.0 / mass;
  const double gain = law.stiffness * law.exponent * law.slope;  // d f / d q = gain u^(e-1)

  // Columns 0, 1: Phi; 2: d/domega; 3: d/dscale. Each holds (dq, dv).
  std::array<double, 2> x{x0[0], x0[1]};
  std::array<std::array<double, 2>, 4> y{};
  y[0] = {1.0, 0.0};
  y[1] = {0.0, 1.0};

  double t = t0;
  int steps = 0;
  // The state reached, for a finish or for the caller's CVODE to go on from.
  const auto reached = [&](bool ok, const char* why) {
    result.ok = ok;
    if (why != nullptr) result.message = why;
    result.t_end = t;
    result.x = Vector(2);
    result.x << x[0], x[1];
    result.phi = Matrix(2, 2);
    result.phi << y[0][0], y[1][0], y[0][1], y[1][1];
    result.psi = Matrix::Zero(2, 2);
    if (columns == 4) result.psi << y[2][0], y[3][0], y[2][1], y[3][1];
    return result;
  };

  Series q{}, v{}, u{}, p{}, r{}, c{}, s{}, stiffness{};
  std::array<Series, 4> yq{}, yv{};
  double last_step = 0.0;
  const double span = t1 - t0;
  while (t < t1) {
    q[0] = x[0];
    v[0] = x[1];
    u[0] = law.offset + law.slope * q[0];
    if (!(u[0] > 0.0)) return reached(false, "the power's base is not positive");
    p[0] = std::pow(u[0], law.exponent);
    r[0] = p[0] / u[0];
    c[0] = std::cos(w * t);
    s[0] = std::sin(w * t);
    for (int j = 0; j < columns; ++j) {
      yq[static_cast<size_t>(j)][0] = y[static_cast<size_t>(j)][0];
      yv[static_cast<size_t>(j)][0] = y[static_cast<size_t>(j)][1];
    }
    for (int k = 0; k < order; ++k) {
      const auto K = static_cast<size_t>(k);
      if (k > 0) {
        u[K] = law.slope * q[K];
        p[K] = PowerTerm(u, p, law.exponent, k);
        r[K] = PowerTerm(u, r, law.exponent - 1.0, k);
        c[K] = -w * s[K - 1] / k;
        s[K] = w * c[K - 1] / k;
      }
      stiffness[K] = gain * r[K];
      const double g = (k == 0 ? mean : 0.0) + a * c[K];
      const double inv = 1.0 / (k + 1);
      q[K + 1] = v[K] * inv;
      v[K + 1] = (g - law.stiffness * p[K] - law.damping * v[K]) * inv_mass * inv;
      for (int j = 0; j < columns; ++j) {
        const Series& zq = yq[static_cast<size_t>(j)];
        double convolution = 0.0;  // coefficient k of stiffness * dq
        for (size_t i = 0; i <= K; ++i) convolution += stiffness[i] * zq[K - i];
        double load_term = 0.0;
        // dg/domega = -a (t0 + h) sin(w (t0 + h)); dg/dscale = unit cos(w (t0 + h)).
        if (j == 2) load_term = -a * (t * s[K] + (k > 0 ? s[K - 1] : 0.0));
        if (j == 3) load_term = unit * c[K];
        yq[static_cast<size_t>(j)][K + 1] = yv[static_cast<size_t>(j)][K] * inv;
        yv[static_cast<size_t>(j)][K + 1] =
            (load_term - convolution - law.damping * yv[static_cast<size_t>(j)][K]) * inv_mass * inv;
      }
    }

    // Step from the last two terms of every component (Jorba & Zou): each term about the
    // tolerance of its group, the state relative to its size and the sensitivities to theirs.
    const double state_scale = std::max(std::abs(x[0]), std::abs(x[1]));
    double sensitivity_scale = 0.0;
    for (int j = 0; j < columns; ++j) {
      sensitivity_scale = std::max({sensitivity_scale, std::abs(y[static_cast<size_t>(j)][0]),
                                    std::abs(y[static_cast<size_t>(j)][1])});
    }
    const double state_tol = options.relative_tolerance * state_scale + options.absolute_tolerance;
    const double sensitivity_tol =
        options.relative_tolerance * sensitivity_scale + options.absolute_tolerance;
    double h = span;
    for (int k = order - 1; k <= order; ++k) {
      const auto K = static_cast<size_t>(k);
      const double state_term = std::max(std::abs(q[K]), std::abs(v[K]));
      if (state_term > 0.0) h = std::min(h, std::pow(state_tol / state_term, 1.0 / k));
      double term = 0.0;
      for (int j = 0; j < columns; ++j) {
        term = std::max({term, std::abs(yq[static_cast<size_t>(j)][K]),
                         std::abs(yv[static_cast<size_t>(j)][K])});
      }
      if (term > 0.0) h = std::min(h, std::pow(sensitivity_tol / term, 1.0 / k));
    }
    // A radius read from two terms can be fooled where they vanish together: grow by at most 4.
    if (last_step > 0.0) h = std::min(h, 4.0 * last_step);
    h = MinimumBound(law, q, v, order, std::min(h, t1 - t));
    if (h < 1e-7 * span) return reached(false, "the steps collapse beside a minimum that nearly grazes");
    if (++steps > 20000) return reached(false, "more than 20000 steps");
    if (ZeroAhead(law, q, v, order, h)) return reached(false, "contact loss ahead");
    const bool last = t + h >= t1;
    if (last) h = t1 - t;
    x = {Horner(q, order, h), Horner(v, order, h)};
    for (int j = 0; j < columns; ++j) {
      y[static_cast<size_t>(j)] = {Horner(yq[static_cast<size_t>(j)], order, h),
                                   Horner(yv[static_cast<size_t>(j)], order, h)};
    }
    last_step = h;
    t = last ? t1 : t + h;
  }
  return reached(true, nullptr);
}

}  // namespace hertzcont
