#include "hertzcont/ode/free_vibration.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "hertzcont/core/check.h"
#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/ode/time_integrator.h"

namespace hertzcont {

BackbonePoint IntegratedBackbone(double alpha, const IntegratorOptions& options) {
  std::string why;
  RequireArgument(CheckField(alpha > 0.0 && alpha <= 1.5, "alpha", alpha,
                             "lie in (0, 1.5] (contact is lost beyond 1.5)", &why),
                  why);
  const HertzContact model(0.0);
  const HarmonicLoad load = HertzContact::Load(0.0, 1.0);
  TimeIntegrator integrator(model, load, options);
  integrator.Reset(0.0, Vector::Constant(1, -alpha), Vector::Zero(1));
  const auto velocity = [](double, const Vector&, const Vector& v) { return v[0]; };
  // The period is below 2 pi / 0.95 for every alpha in contact: 4 pi bounds each search.
  const double limit = 4.0 * std::numbers::pi;
  const StopCondition at_maximum{velocity, -1};
  if (integrator.Advance(limit, nullptr, &at_maximum) != AdvanceStatus::kStopped) {
    throw std::runtime_error("IntegratedBackbone: no maximum found (" + integrator.message() + ")");
  }
  BackbonePoint point;
  point.alpha = alpha;
  point.eta_max = integrator.state().q[0];
  const StopCondition at_minimum{velocity, +1};
  if (integrator.Advance(limit, nullptr, &at_minimum) != AdvanceStatus::kStopped) {
    throw std::runtime_error("IntegratedBackbone: no period found (" + integrator.message() + ")");
  }
  point.period = integrator.state().tau;
  point.omega0 = 2.0 * std::numbers::pi / point.period;
  point.nodes = static_cast<int>(integrator.num_steps());
  point.converged = true;
  return point;
}

}  // namespace hertzcont
