#include "hertzcont/ode/steady_state.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "hertzcont/core/check.h"
#include "hertzcont/fourier/harmonic_analyzer.h"

namespace hertzcont {
namespace {

const char* TerminationName(SteadyStateTermination t) {
  switch (t) {
    case SteadyStateTermination::kNotCalled: return "not called";
    case SteadyStateTermination::kConverged: return "converged";
    case SteadyStateTermination::kMaxPeriods: return "max periods reached";
    case SteadyStateTermination::kIntegratorFailure: return "integrator failure";
  }
  return "?";
}

double StateNorm(const OscillatorState& s) {
  return std::max(s.q.lpNorm<Eigen::Infinity>(), s.v.lpNorm<Eigen::Infinity>());
}

double StateDistance(const OscillatorState& a, const OscillatorState& b) {
  return std::max((a.q - b.q).lpNorm<Eigen::Infinity>(), (a.v - b.v).lpNorm<Eigen::Infinity>());
}

// Validates the inputs of a period analysis and sets up an empty response for the load.
PeriodicResponse NewResponse(const HarmonicLoad& load, const SteadyStateOptions& options,
                             const char* caller) {
  RequireValid(options, "SteadyStateOptions");
  RequireArgument(std::isfinite(load.omega) && load.omega > 0.0,
                  std::string(caller) + ": omega = " + FormatValue(load.omega) + " must be > 0");
  PeriodicResponse r;
  r.omega = load.omega;
  r.period = options.period_multiple * 2.0 * std::numbers::pi / load.omega;
  r.summary.message.clear();
  return r;
}

}  // namespace

bool SteadyStateOptions::IsValid(std::string* why) const {
  return CheckNested(integrator, "integrator", why) &&
         CheckField(tolerance > 0.0 && tolerance < 1e-2, "tolerance", tolerance,
                    "lie in (0, 1e-2)", why) &&
         CheckField(max_periods >= 2, "max_periods", max_periods, "be >= 2", why) &&
         CheckField(samples_per_period >= 8, "samples_per_period", samples_per_period, "be >= 8",
                    why) &&
         CheckField(num_harmonics >= 1 && 2 * num_harmonics < samples_per_period, "num_harmonics",
                    num_harmonics, "lie in [1, samples_per_period / 2)", why) &&
         CheckField(period_multiple >= 1 && period_multiple <= 16, "period_multiple",
                    period_multiple, "lie in [1, 16]", why);
}

std::string SteadyStateSummary::BriefReport() const {
  return std::string("steady state: ") + TerminationName(termination) + " after " +
         std::to_string(periods) + " periods, estimated error " + FormatValue(estimated_error) +
         ", contraction " + FormatValue(contraction) + ", " + std::to_string(steps) +
         " CVODE steps, " + FormatValue(seconds) + " s" + (message.empty() ? "" : " (" + message + ")");
}

PeriodicResponse FindSteadyState(const Oscillator& model, const HarmonicLoad& load,
                                 const Vector& q, const Vector& v,
                                 const SteadyStateOptions& options,
                                 const SteadyStateProgress& progress) {
  const auto start_time = std::chrono::steady_clock::now();
  PeriodicResponse r = NewResponse(load, options, "FindSteadyState");
  SteadyStateSummary& summary = r.summary;

  TimeIntegrator integrator(model, load, options.integrator);
  integrator.Reset(0.0, q, v);
  OscillatorState previous = integrator.state();
  double previous_step = INFINITY;
  const auto finish = [&](SteadyStateTermination t) {
    summary.termination = t;
    summary.steps = integrator.num_steps();
    summary.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  };

  bool converged = false;
  for (int k = 1; k <= options.max_periods; ++k) {
    if (integrator.Advance(k * r.period) == AdvanceStatus::kFailed) {
      summary.message = integrator.message();
      summary.periods = k;
      finish(SteadyStateTermination::kIntegratorFailure);
      return r;
    }
    const OscillatorState& current = integrator.state();
    const double step = StateDistance(current, previous) / std::max(1.0, StateNorm(current));
    const double rho = step / previous_step;
    // Linear convergence x_k - x* ~ rho^k: the remaining distance is step rho / (1 - rho).
    // Until rho settles below 1 the step itself is the only honest estimate.
    summary.contraction = rho;
    summary.estimated_error = (rho < 1.0) ? step * std::max(rho / (1.0 - rho), 1.0) : step;
    summary.periods = k;
    if (progress) progress(k, summary.estimated_error);
    if (k >= 3 && rho < 1.0 && summary.estimated_error <= options.tolerance) {
      converged = true;
      break;
    }
    previous = current;
    previous_step = step;
  }
  if (!converged) {
    summary.message = "the stroboscopic state did not settle to tolerance " +
                      FormatValue(options.tolerance);
    finish(SteadyStateTermination::kMaxPeriods);
    return r;
  }

  PeriodicResponse analysed = AnalysePeriod(model, load, integrator.state(), options);
  analysed.summary.periods = summary.periods;
  analysed.summary.estimated_error = summary.estimated_error;
  analysed.summary.contraction = summary.contraction;
  analysed.summary.steps += integrator.num_steps();
  analysed.summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return analysed;
}



PeriodicResponse AnalysePeriod(const Oscillator& model, const HarmonicLoad& load,
                               const OscillatorState& start, const SteadyStateOptions& options) {
  PeriodicResponse r = NewResponse(load, options, "AnalysePeriod");
  SteadyStateSummary& summary = r.summary;
  IntegratorOptions with_load = options.integrator;
  with_load.load_integrals = true;
  TimeIntegrator integrator(model, load, with_load);
  integrator.Reset(start.tau, start.q, start.v);
  const auto finish = [&](SteadyStateTermination t) {
    summary.termination = t;
    summary.steps = integrator.num_steps();
  };
  // Sample the period uniformly.
  r.start = integrator.state();
  const int n = options.samples_per_period;
  r.tau.resize(static_cast<size_t>(n));
  r.q0.resize(static_cast<size_t>(n));
  r.v0.resize(static_cast<size_t>(n));
  r.force0.resize(static_cast<size_t>(n));
  Vector force;
  // The state at every sample: the extrema below are located from the sample before them
  // rather than by integrating again from the period's start (that had been half of the
  // analysis' integration).
  std::vector<OscillatorState> checkpoints(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    const double t = r.start.tau + j * r.period / n;
    if (j > 0 && integrator.Advance(t, &r.switches) == AdvanceStatus::kFailed) {
      summary.message = integrator.message();
      finish(SteadyStateTermination::kIntegratorFailure);
      return r;
    }
    const OscillatorState& s = integrator.state();
    checkpoints[static_cast<size_t>(j)] = s;
    model.Force(s.q, s.v, s.contacts, &force, nullptr, nullptr);
    r.tau[static_cast<size_t>(j)] = t;
    r.q0[static_cast<size_t>(j)] = s.q[0];
    r.v0[static_cast<size_t>(j)] = s.v[0];
    r.force0[static_cast<size_t>(j)] = force[0];
  }
  if (integrator.Advance(r.start.tau + r.period, &r.switches) == AdvanceStatus::kFailed) {
    summary.message = integrator.message();
    finish(SteadyStateTermination::kIntegratorFailure);
    return r;
  }
  const HarmonicAnalyzer analyzer(n);
  r.q0_harmonics = analyzer.Analyze(r.q0, options.num_harmonics);
  r.force_harmonics = analyzer.Analyze(r.force0, options.num_harmonics);
  if (!r.switches.empty()) {
    // The uniform samples' mean is spectrally accurate for a smooth load, but the damping
    // force's jump at a switch (2 zeta eta' at impact) and the load's start like
    // (tau - tau_switch)^(3/2) leave it O(1/N) there: 3e-5 in ft_rms with 256 samples on an
    // impacting orbit of sigma = 0.018, zeta = 0.005, and 5.8e-4 in the mean load at
    // sigma = 0.5, zeta = 0.05, omega = 0.8. The integrator's quadratures are exact across
    // the switches.
    const double mean = integrator.LoadIntegral(1) / r.period;
    const double mean_square = integrator.LoadIntegral(2) / r.period;
    r.force_harmonics.mean = mean;
    r.force_harmonics.rms_fluctuation = std::sqrt(std::max(mean_square - mean * mean, 0.0));
  }

  // Extrema: from the sample before the extreme sample, integrate to where q0' changes sign.
  const auto locate = [&](int k, int direction, double* tau) {
    const int from = (k - 1 + n) % n;
    const double t_from = r.start.tau + from * r.period / n;
    const OscillatorState& c = checkpoints[static_cast<size_t>(from)];
    integrator.Reset(c.tau, c.q, c.v);
    StopCondition stop{[](double, const Vector&, const Vector& vel) { return vel[0]; },
                       direction};
    const double t_limit = t_from + 3.0 * r.period / n;
    double best = r.q0[static_cast<size_t>(k)];
    *tau = r.tau[static_cast<size_t>(k)];
    if (integrator.Advance(t_limit, nullptr, &stop) == AdvanceStatus::kStopped) {
      const double located = integrator.state().q[0];
      if (direction > 0 ? located <= best : located >= best) {
        best = located;
        *tau = integrator.state().tau;
      }
    }
    return best;
  };
  const auto min_it = std::min_element(r.q0.begin(), r.q0.end());
  const auto max_it = std::max_element(r.q0.begin(), r.q0.end());
  r.q0_min = locate(static_cast<int>(min_it - r.q0.begin()), +1, &r.tau_min);
  r.q0_max = locate(static_cast<int>(max_it - r.q0.begin()), -1, &r.tau_max);
  finish(SteadyStateTermination::kConverged);
  return r;
}

}  // namespace hertzcont
