#pragma once
/// Periodic steady state of a forced oscillator by time integration: periods are integrated
/// until the stroboscopic state stops moving, then one period is sampled and analysed.
#include <functional>
#include <string>
#include <vector>

#include "hertzcont/fourier/harmonics.h"
#include "hertzcont/model/oscillator.h"
#include "hertzcont/ode/integrator_options.h"
#include "hertzcont/ode/time_integrator.h"

namespace hertzcont {

struct SteadyStateOptions {
  IntegratorOptions integrator{};
  /// Estimated distance of the stroboscopic state to the periodic orbit, relative to
  /// max(1, |state|): |x_k - x_{k-1}| rho / (1 - rho), rho the observed contraction per period.
  double tolerance{1e-9};
  int max_periods{20000};         ///< give up after this many forcing periods
  int samples_per_period{256};    ///< uniform samples of the analysed period (>= 8)
  int num_harmonics{8};           ///< harmonics reported (< samples_per_period / 2)
  /// The orbit's period in forcing periods (2 for a period-doubled orbit): the stroboscope,
  /// the analysed period and the harmonics' base frequency omega / period_multiple follow it.
  int period_multiple{1};

  bool IsValid(std::string* why) const;
};

enum class SteadyStateTermination { kNotCalled, kConverged, kMaxPeriods, kIntegratorFailure };

struct SteadyStateSummary {
  SteadyStateTermination termination{SteadyStateTermination::kNotCalled};
  std::string message{"FindSteadyState was not called."};
  int periods{};               ///< forcing periods integrated before the analysed one
  double estimated_error{};    ///< final estimate of the distance to the periodic orbit
  double contraction{};        ///< observed contraction of the stroboscopic map per period
  long steps{};                ///< CVODE steps in all
  double seconds{};            ///< wall time

  bool converged() const { return termination == SteadyStateTermination::kConverged; }
  std::string BriefReport() const;
};

/// One analysed period of a steady state. Response coordinate: degree of freedom 0.
struct PeriodicResponse {
  double omega{};
  double period{};
  OscillatorState start;                 ///< state at the start of the analysed period
  std::vector<double> tau;               ///< sample times, start.tau + j period / N
  std::vector<double> q0, v0, force0;    ///< q[0], q'[0] and f[0] (the contact load) at tau
  double q0_min{}, q0_max{};             ///< extrema of q[0], located to integrator accuracy
  double tau_min{}, tau_max{};           ///< where they are reached
  Harmonics q0_harmonics;                ///< harmonics of q[0] (phase omega (tau - start.tau))
  Harmonics force_harmonics;             ///< harmonics of f[0]; its rms_fluctuation is ft_rms
  std::vector<SwitchEvent> switches;     ///< contact switches in the analysed period
  SteadyStateSummary summary;
};

/// Analyses one period from a state on a periodic orbit (stable or not): uniform samples,
/// harmonics, located extrema and the switches in the period. summary.termination is
/// kConverged unless CVODE fails.
PeriodicResponse AnalysePeriod(const Oscillator& model, const HarmonicLoad& load,
                               const OscillatorState& start, const SteadyStateOptions& options);

/// Called after each integrated period: (period index, current error estimate).
using SteadyStateProgress = std::function<void(int period, double estimated_error)>;

/// Integrates from (q, v) at tau = 0. Throws std::invalid_argument on bad options or an
/// unforced load (omega must be > 0); non-convergence is reported in the summary.
PeriodicResponse FindSteadyState(const Oscillator& model, const HarmonicLoad& load,
                                 const Vector& q, const Vector& v,
                                 const SteadyStateOptions& options = {},
                                 const SteadyStateProgress& progress = nullptr);

}  // namespace hertzcont
