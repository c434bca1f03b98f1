#pragma once
/// Periodic orbits of a forced Oscillator by single shooting: the unknown is the state
/// x0 = (q, q') at forcing phase zero, the residual x(T) - x0 over one forcing period
/// T = 2 pi / omega. Its Jacobian is the monodromy matrix, built segment by segment across
/// contact switches: contact phases by CVODE on the variational equations, free flights in
/// closed form, and the saltation matrix at every switch, so it is exact for impacting orbits.
/// A ContinuationProblem in lambda = omega or lambda = forcing scale, like HarmonicBalance.
#include <complex>
#include <string>
#include <vector>

#include "hertzcont/continuation/continuation_problem.h"
#include "hertzcont/model/oscillator.h"
#include "hertzcont/ode/integrator_options.h"
#include "hertzcont/ode/steady_state.h"
#include "hertzcont/ode/time_integrator.h"

namespace hertzcont {

struct ShootingOptions {
  IntegratorOptions integrator{};
  bool stability_monitor{true};  ///< monitor: largest Floquet multiplier modulus minus one

  bool IsValid(std::string* why) const;
};

/// One period from x0 with its sensitivities.
struct ShootingFlow {
  bool ok{};
  std::string message;
  Vector end;                        ///< x(T)
  Matrix monodromy;                  ///< d x(T) / d x0 (saltation included)
  Vector parameter_sensitivity;      ///< d x(T) / d lambda at fixed x0 (including dT/dlambda)
  std::vector<SwitchEvent> switches;
};

class Shooting final : public ContinuationProblem {
 public:
  enum class Parameter { kOmega, kForcingScale };

  Shooting(const Oscillator& model, const HarmonicLoad& load, const ShootingOptions& options = {},
           Parameter parameter = Parameter::kOmega);

  int num_unknowns() const override { return 2 * n_; }
  bool Evaluate(const Vector& u, double lambda, Vector* residual, Matrix* jacobian_u,
                Vector* jacobian_lambda) const override;
  /// Monitors: the smallest gap over the orbit (one-contact, one-degree-of-freedom models),
  /// then the largest multiplier modulus minus one.
  int num_monitors() const override;
  MonitorKind monitor_kind(int i) const override;
  void Monitors(const Vector& u, double lambda, Vector* values) const override;
  /// The orbit from u over one period: samples, located extrema, harmonics (ode/AnalysePeriod).
  PeriodicResponse Analyse(const Vector& u, double lambda) const;

  /// Integrates one period from u = (q0, v0) with the monodromy and parameter sensitivity.
  ShootingFlow Flow(const Vector& u, double lambda) const;
  /// Floquet multipliers (eigenvalues of the monodromy), by decreasing modulus.
  std::vector<std::complex<double>> FloquetMultipliers(const Vector& u, double lambda) const;
  HarmonicLoad LoadAt(double lambda) const;
  double OmegaAt(double lambda) const;

 private:
  const Oscillator& model_;
  HarmonicLoad load_;
  ShootingOptions options_;
  Parameter parameter_;
  int n_;
  bool grazing_monitor_;
  Matrix mass_inverse_;
};

}  // namespace hertzcont
