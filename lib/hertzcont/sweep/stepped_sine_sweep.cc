#include "hertzcont/sweep/stepped_sine_sweep.h"

#include <chrono>
#include <cmath>

#include "hertzcont/core/check.h"

namespace hertzcont {

bool SteppedSineOptions::IsValid(std::string* why) const {
  return CheckNested(steady_state, "steady_state", why) &&
         CheckField(std::isfinite(omega_start) && omega_start > 0.0, "omega_start", omega_start,
                    "be > 0", why) &&
         CheckField(std::isfinite(omega_end) && omega_end > 0.0 && omega_end != omega_start,
                    "omega_end", omega_end, "be > 0 and differ from omega_start", why) &&
         CheckField(steps >= 2, "steps", steps, "be >= 2", why) &&
         CheckField(jump_threshold > 0.0, "jump_threshold", jump_threshold, "be > 0", why);
}

SweepResult SteppedSineSweep(const Oscillator& model, const HarmonicLoad& load, const Vector& q,
                             const Vector& v, const SteppedSineOptions& options,
                             const SweepProgress& progress) {
  RequireValid(options, "SteppedSineOptions");
  const auto start = std::chrono::steady_clock::now();
  SweepResult result;
  result.summary.message.clear();
  Vector q_now = q, v_now = v;
  HarmonicLoad step_load = load;
  for (int i = 0; i < options.steps; ++i) {
    const double omega = options.omega_start +
                         (options.omega_end - options.omega_start) * i / (options.steps - 1);
    step_load.omega = omega;
    const PeriodicResponse r = FindSteadyState(model, step_load, q_now, v_now, options.steady_state);
    result.summary.periods += r.summary.periods;
    if (!r.summary.converged()) {
      result.summary.message = "no steady state at omega = " + FormatValue(omega) + ": " +
                               r.summary.BriefReport();
      break;
    }
    // The next frequency starts where this one is, at forcing phase zero.
    q_now = r.start.q;
    v_now = r.start.v;
    result.points.push_back(SweepPoint{omega, r.q0_min, r.q0_max,
                                       r.force_harmonics.rms_fluctuation,
                                       r.q0_harmonics.Amplitude(1), r.q0_harmonics,
                                       r.summary.periods});
    if (result.points.size() >= 2) {
      const SweepPoint& a = result.points[result.points.size() - 2];
      const SweepPoint& b = result.points.back();
      if (std::abs(b.ft_rms - a.ft_rms) > options.jump_threshold * std::max(a.ft_rms, b.ft_rms)) {
        result.jumps.push_back(SweepJump{b.omega, a.omega, a.ft_rms, b.ft_rms});
      }
    }
    if (progress) progress(i, omega);
  }
  result.summary.converged = static_cast<int>(result.points.size()) == options.steps;
  result.summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace hertzcont
