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
    result.points.push_back(SweepPoint{omega, r.q0_min, r.q0_max, r.force_harmonics.rms_fluctuation,
                                       r.q0_harmonics.Amplitude(1), r.q0_harmonics,
                                       r.summary.periods});
    if (progress) progress(i, omega);
  }
  // Jumps: steps whose change of ft_rms exceeds the threshold and is over three times both
  // neighbouring steps' changes. On a resonance's flank coarse steps change ft_rms by more
  // than the threshold at every step, and a test of each change alone had flagged each of
  // them (the benchmark curve down from 1.06 in 5 steps: 0.074 -> 0.104 -> 0.171 -> 0.346 ->
  // 0.605, growing 1.5-2.7 fold a step), though the scan stays on its branch. A jump leaves
  // the steps beside it small: 0.39 against 0.004-0.04 at the benchmark's upward jump; at
  // sigma = 0.1, zeta = 0.01 in steps of 0.05, 0.62 against 0.13 and 0.16.
  constexpr double kBesideJump = 3.0;
  const auto& p = result.points;
  for (size_t k = 0; k + 1 < p.size(); ++k) {
    const double change = std::abs(p[k + 1].ft_rms - p[k].ft_rms);
    double beside = 0.0;
    if (k > 0) beside = std::abs(p[k].ft_rms - p[k - 1].ft_rms);
    if (k + 2 < p.size()) beside = std::max(beside, std::abs(p[k + 2].ft_rms - p[k + 1].ft_rms));
    if (change > options.jump_threshold * std::max(p[k].ft_rms, p[k + 1].ft_rms) &&
        change > kBesideJump * beside) {
      result.jumps.push_back(SweepJump{p[k + 1].omega, p[k].omega, p[k].ft_rms, p[k + 1].ft_rms});
    }
  }
  result.summary.converged = static_cast<int>(result.points.size()) == options.steps;
  result.summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace hertzcont
