#pragma once
/// Periodic orbits of a forced Oscillator by single shooting: the unknown is the state
/// x0 = (q, q') at tau = section_time (0 by default), the residual x(T) - x0 over one forcing period
/// T = 2 pi / omega. Its Jacobian is the monodromy matrix, built segment by segment across
/// contact switches: contact phases on the variational equations (Taylor series for power-law
/// contacts, CVODE otherwise and near switches), free flights in closed form, and the
/// saltation matrix at every switch, so it is exact for impacting orbits.
/// A ContinuationProblem in lambda = omega or lambda = forcing scale, like HarmonicBalance.
#include <cmath>
#include <complex>
#include <map>
#include <string>
#include <vector>

#include "hertzcont/continuation/continuation_problem.h"
#include "hertzcont/model/oscillator.h"
#include "hertzcont/ode/integrator_options.h"
#include "hertzcont/ode/steady_state.h"
#include "hertzcont/ode/time_integrator.h"
#include "hertzcont/periodic/two_parameter.h"

namespace hertzcont {

struct ShootingOptions {
  IntegratorOptions integrator{};
  bool stability_monitor{true};  ///< monitor: largest Floquet multiplier modulus minus one
  /// The orbit's period in forcing periods: 2 shoots over two of them, for the period-doubled
  /// orbits born where a multiplier passes -1 (the monodromy is then that of P^2).
  int periods{1};
  /// The time tau_s of the section: the unknown is x(tau_s), the residual x(tau_s + T) - x0.
  /// The period map is not differentiable at orbits that switch contact exactly at the
  /// section (the saltation falls at its start on one side, at its end on the other; the
  /// multipliers agree), so a section away from the switches suits Newton best.
  double section_time{0.0};

  bool IsValid(std::string* why) const;
};

/// The flow from x0 (one period, or up to a time) with its sensitivities.
struct ShootingFlow {
  bool ok{};
  std::string message;
  Vector end;                        ///< x(T), or x(t_end)
  Matrix monodromy;                  ///< d x(T) / d x0 (saltation included)
  /// d x(T) / d(omega, scale) at fixed x0, 2n x 2; over a period including dT/domega.
  Matrix load_sensitivity;
  Vector parameter_sensitivity;      ///< the lambda column of load_sensitivity (Flow only)
  std::vector<SwitchEvent> switches;
};

class Shooting final : public ContinuationProblem, public TwoParameterPeriodic {
 public:
  enum class Parameter { kOmega, kForcingScale };

  Shooting(const Oscillator& model, const HarmonicLoad& load, const ShootingOptions& options = {},
           Parameter parameter = Parameter::kOmega);

  int num_unknowns() const override { return 2 * n_; }
  /// |x0|: the integrator's noise is relative to the state (far flights: |eta| ~ 70).
  double ToleranceScale(const Eigen::Ref<const Vector>& u) const override {
    return u.lpNorm<Eigen::Infinity>();
  }
  bool Evaluate(const Vector& u, double lambda, Vector* residual, Matrix* jacobian_u,
                Vector* jacobian_lambda) const override;
  bool EvaluateAt(const Vector& u, double omega, double scale, Vector* residual,
                  Matrix* jacobian_u, Matrix* jacobian_p) const override;
  /// From the located minimum of q[0] (one contact, one degree of freedom), with the gradient
  /// of the state there in x0 and (omega, scale).
  bool LeastGapAt(const Vector& u, double omega, double scale, double* gap, Vector* gradient_u,
                  Vector* gradient_p) const override;

  /// Monitors: the smallest gap over the orbit (one-contact, one-degree-of-freedom models),
  /// then the largest multiplier modulus minus one, then det(monodromy + I) (period doubling).
  int num_monitors() const override;
  MonitorKind monitor_kind(int i) const override;
  void Monitors(const Vector& u, double lambda, Vector* values) const override;
  /// The orbit from u over one period: samples, located extrema, harmonics (ode/AnalysePeriod).
  PeriodicResponse Analyse(const Vector& u, double lambda) const;
  PeriodicResponse AnalyseAt(const Vector& u, double omega, double scale) const;

  /// Integrates one period from u = (q0, v0) with the monodromy and parameter sensitivity.
  ShootingFlow Flow(const Vector& u, double lambda) const;
  /// The flow from u at tau = section_time under frequency omega and forcing scale `scale`,
  /// to tau = t_end (> section_time; one period on when t_end <= 0).
  ShootingFlow FlowTo(const Vector& u, double omega, double scale, double t_end) const;
  /// The flow from u at t_start to t_end. Its omega sensitivity includes the boundary times'
  /// own dependence on omega (d t_start / d omega, d t_end / d omega), as segments of a
  /// period fixed in phase have (MultipleShooting).
  ShootingFlow FlowBetween(const Vector& u, double omega, double scale, double t_start,
                           double t_end, double d_start_d_omega, double d_end_d_omega) const;
  /// Floquet multipliers (eigenvalues of the monodromy), by decreasing modulus.
  std::vector<std::complex<double>> FloquetMultipliers(const Vector& u, double lambda) const;
  HarmonicLoad LoadAt(double lambda) const;
  HarmonicLoad LoadAt(double omega, double scale) const;
  double OmegaAt(double lambda) const;
  double ScaleAt(double lambda) const;
  double section_time() const { return options_.section_time; }
  Parameter parameter() const { return parameter_; }

 private:
  const Oscillator& model_;
  HarmonicLoad load_;
  ShootingOptions options_;
  Parameter parameter_;
  int n_;
  bool grazing_monitor_;
  Matrix mass_inverse_;
  // Analyses by exact (u, lambda): the grazing monitor analyses every accepted point, and the
  // curve's summaries ask for the same points again (they had been 15 % of a curve). Bounded;
  // one Shooting per thread, like HarmonicBalance's work buffers.
  mutable std::map<std::vector<double>, PeriodicResponse> analyses_;
  mutable Vector last_flow_u_;
  mutable double last_flow_lambda_{NAN};
  mutable ShootingFlow last_flow_;
};

}  // namespace hertzcont
