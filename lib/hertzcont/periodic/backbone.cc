#include "hertzcont/periodic/backbone.h"

#include <Eigen/LU>
#include <cmath>
#include <numbers>

#include "hertzcont/analytic/multiple_scales.h"
#include "hertzcont/core/check.h"
#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/ode/time_integrator.h"

namespace hertzcont {
namespace {

void RequireAlpha(double alpha) {
  std::string why;
  RequireArgument(CheckField(std::isfinite(alpha) && alpha > 0.0 && alpha <= 1.5, "alpha", alpha,
                             "lie in (0, 1.5] (contact is lost beyond 1.5)", &why),
                  why);
}

}  // namespace

BackbonePoint ShootingBackbone(double alpha, const IntegratorOptions& options) {
  RequireAlpha(alpha);
  RequireValid(options, "IntegratorOptions");
  const HertzContact model(0.0);
  const HarmonicLoad load = HertzContact::Load(0.0, 1.0);
  BackbonePoint point;
  point.alpha = alpha;
  // x(t) from x0 = (-alpha, 0), and the field there.
  const auto flow = [&](double t, Vector* x, Vector* field) {
    TimeIntegrator integrator(model, load, options);
    integrator.Reset(0.0, Vector::Constant(1, -alpha), Vector::Zero(1));
    if (integrator.Advance(t) == AdvanceStatus::kFailed) return false;
    const OscillatorState& s = integrator.state();
    x->resize(2);
    *x << s.q[0], s.v[0];
    field->resize(2);
    *field << s.v[0], 1.0 - model.ContactLoad(s.q[0], 0.0);
    return true;
  };
  // Steps below the integrator's noise (its relative tolerance, amplified ~10x over a
  // period) cannot be resolved: stop there.
  const double resolution = 10.0 * options.relative_tolerance;
  // Gauss-Newton on r(T) = x(T) - target: the residual vanishes at the solution, so the
  // convergence is quadratic. From multiple scales the first guess is within O(alpha^3).
  const auto solve = [&](double t, const Vector& target, double* result) {
    for (int iteration = 0; iteration < 30; ++iteration) {
      Vector x, f;
      if (!flow(t, &x, &f)) return false;
      const Vector r = x - target;
      const double step = -f.dot(r) / f.squaredNorm();
      t += step;
      if (std::abs(step) < resolution * t) {
        *result = t;
        return true;
      }
    }
    return false;
  };
  const double guess = 2.0 * std::numbers::pi / FreeMultipleScales(alpha).omega0;
  Vector start(2);
  start << -alpha, 0.0;
  double period = 0.0, half = 0.0;
  if (!solve(guess, start, &period)) return point;
  // The maximum: where eta' = 0 again, half way round (the orbit is symmetric in time).
  {
    double t = 0.5 * period;
    bool found = false;
    for (int iteration = 0; iteration < 30 && !found; ++iteration) {
      Vector x, f;
      if (!flow(t, &x, &f)) return point;
      const double step = -x[1] / f[1];
      t += step;
      found = std::abs(step) < resolution * t;
    }
    if (!found) return point;
    half = t;
  }
  Vector x, f;
  if (!flow(half, &x, &f)) return point;
  point.period = period;
  point.omega0 = 2.0 * std::numbers::pi / period;
  point.eta_max = x[0];
  point.converged = true;
  return point;
}

BackbonePoint HarmonicBalanceBackbone(double alpha, const HarmonicBalanceOptions& options) {
  RequireAlpha(alpha);
  RequireValid(options, "HarmonicBalanceOptions");
  RequireArgument(options.subharmonic == 1, "HarmonicBalanceBackbone: subharmonic must be 1");
  const HertzContact model(0.0);
  HarmonicBalanceOptions o = options;
  o.hill_harmonics = 0;
  HarmonicBalance hb(model, HertzContact::Load(0.0, 0.0), o);
  BackbonePoint point;
  point.alpha = alpha;
  // Unknowns y = (c0, a_1..a_H, omega); equations: the constant and cosine rows of the HB
  // residual (the sine rows vanish for an even orbit of the undamped system), and
  // eta(0) = c0 + sum a_k = -alpha.
  const MultipleScalesFree ms = FreeMultipleScales(alpha);
  Vector y = Vector::Zero(hb.harmonics() + 2);
  y[0] = ms.mean;
  y[1] = ms.h1;
  if (hb.harmonics() >= 2) y[2] = ms.h2;
  y[y.size() - 1] = ms.omega0;
  for (int round = 0; round < 8; ++round) {
    const int h = hb.harmonics();
    const auto full = [&](const Vector& reduced) {
      Vector u = Vector::Zero(2 * h + 1);
      u[0] = reduced[0];
      for (int k = 1; k <= h; ++k) u[2 * k - 1] = reduced[k];
      return u;
    };
    bool converged = false;
    for (int iteration = 0; iteration < 40 && !converged; ++iteration) {
      const double omega = y[h + 1];
      Vector r, d_omega;
      Matrix j;
      Matrix jp;
      if (!hb.EvaluateAt(full(y), omega, 1.0, &r, &j, &jp)) return point;
      Vector g(h + 2);
      Matrix jg = Matrix::Zero(h + 2, h + 2);
      g[0] = r[0];
      jg(0, 0) = j(0, 0);
      for (int k = 1; k <= h; ++k) jg(0, k) = j(0, 2 * k - 1);
      jg(0, h + 1) = jp(0, 0);
      for (int i = 1; i <= h; ++i) {
        g[i] = r[2 * i - 1];
        jg(i, 0) = j(2 * i - 1, 0);
        for (int k = 1; k <= h; ++k) jg(i, k) = j(2 * i - 1, 2 * k - 1);
        jg(i, h + 1) = jp(2 * i - 1, 0);
      }
      g[h + 1] = y.head(h + 1).sum() + alpha;
      jg.row(h + 1).head(h + 1).setOnes();
      const Vector step = jg.partialPivLu().solve(-g);
      y += step;
      converged = step.lpNorm<Eigen::Infinity>() < 1e-13;
    }
    if (!converged) return point;
    // Refine H from the tail of the harmonics, as along a branch.
    const Vector u = full(y);
    if (!hb.Adapt(u, y[h + 1], AdaptPurpose::kEventPoint)) {
      const OrbitSummary s = hb.Summarize(u, y[h + 1]);
      point.omega0 = y[h + 1];
      point.period = 2.0 * std::numbers::pi / point.omega0;
      point.eta_max = s.eta_max;
      point.nodes = h;
      point.converged = true;
      return point;
    }
    const int h_new = hb.harmonics();
    Vector carried = Vector::Zero(h_new + 2);
    carried.head(std::min(h, h_new) + 1) = y.head(std::min(h, h_new) + 1);
    carried[h_new + 1] = y[h + 1];
    y = carried;
  }
  return point;
}

}  // namespace hertzcont
