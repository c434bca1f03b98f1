#include "hertzcont/ode/free_vibration.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "hertzcont/core/check.h"
#include "hertzcont/fourier/harmonic_analyzer.h"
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

double GrazingFreeOrbit::sigma_star_per_zeta() const {
  return 2.0 * dissipation / (std::numbers::pi * fundamental);
}

GrazingFreeOrbit MeasureGrazingFreeOrbit(const IntegratorOptions& options) {
  const BackbonePoint backbone = IntegratedBackbone(1.5, options);
  const HertzContact model(0.0);
  TimeIntegrator integrator(model, HertzContact::Load(0.0, 1.0), options);
  // From the maximum, well inside contact: the samples then avoid the grazing point itself.
  integrator.Reset(0.0, Vector::Constant(1, backbone.eta_max), Vector::Zero(1));
  constexpr int kSamples = 4096;
  std::vector<double> eta(kSamples);
  double sum_v2 = 0.0;
  for (int j = 0; j < kSamples; ++j) {
    const double tau = backbone.period * j / kSamples;
    if (j > 0 && integrator.Advance(tau) == AdvanceStatus::kFailed) {
      throw std::runtime_error("MeasureGrazingFreeOrbit: " + integrator.message());
    }
    eta[static_cast<size_t>(j)] = integrator.state().q[0];
    sum_v2 += integrator.state().v[0] * integrator.state().v[0];
  }
  GrazingFreeOrbit orbit;
  orbit.omega0 = backbone.omega0;
  orbit.fundamental = HarmonicAnalyzer(kSamples).Analyze(eta, 1).Amplitude(1);
  orbit.dissipation = sum_v2 * backbone.period / kSamples;
  return orbit;
}

}  // namespace hertzcont
