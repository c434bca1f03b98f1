#pragma once
/// An experiment-like stepped-sine scan by time integration: at each frequency the oscillator
/// runs to its steady state starting from where the previous frequency left it, so a scan
/// follows one branch until that branch ends and then jumps, as a rig on a shaker does.
#include <functional>
#include <string>
#include <vector>

#include "hertzcont/fourier/harmonics.h"
#include "hertzcont/model/oscillator.h"
#include "hertzcont/ode/steady_state.h"

namespace hertzcont {

struct SteppedSineOptions {
  double omega_start{0.9};  ///< first frequency
  double omega_end{1.05};   ///< last frequency (below omega_start: a decreasing scan)
  int steps{151};           ///< frequencies, endpoints included (>= 2)
  SteadyStateOptions steady_state{};
  /// A change of ft_rms between neighbouring frequencies above this (relative to ft_rms)
  /// and over three times the changes of the steps on either side is a jump.
  double jump_threshold{0.25};

  bool IsValid(std::string* why) const;
};

struct SweepPoint {
  double omega{};
  double eta_min{}, eta_max{}, ft_rms{}, amp_h1{};
  Harmonics eta_harmonics;
  int periods{};  ///< forcing periods to reach the steady state
};

/// A jump seen by the scan: arriving at omega, ft_rms went from `from` to `to`.
struct SweepJump {
  double omega{};
  double previous_omega{};
  double from{}, to{};
};

struct SweepSummary {
  bool converged{};
  std::string message{"SteppedSineSweep was not called."};
  long periods{};
  double seconds{};
};

struct SweepResult {
  std::vector<SweepPoint> points;
  std::vector<SweepJump> jumps;
  SweepSummary summary;
};

/// Called after each frequency: (index, omega).
using SweepProgress = std::function<void(int index, double omega)>;

/// Scans load (load.omega is ignored) from the state (q, v). Stops at the first frequency
/// whose steady state does not converge (summary.converged false, message says where).
SweepResult SteppedSineSweep(const Oscillator& model, const HarmonicLoad& load, const Vector& q,
                             const Vector& v, const SteppedSineOptions& options,
                             const SweepProgress& progress = nullptr);

}  // namespace hertzcont
