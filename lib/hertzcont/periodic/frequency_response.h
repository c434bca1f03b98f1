#pragma once
/// Frequency-response curves of the Hertz contact by harmonic balance and continuation in
/// omega: the branch with SPEC.md's fields, its folds (jumps), grazing points and stability.
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "hertzcont/continuation/branch.h"
#include "hertzcont/continuation/continuation_options.h"
#include "hertzcont/periodic/harmonic_balance.h"
#include "hertzcont/periodic/shooting.h"

namespace hertzcont {

/// The periodic solver under the continuation.
enum class PeriodicMethod {
  kHarmonicBalance,  ///< fast and spectrally accurate for smooth orbits
  kShooting,         ///< exact with contact loss (located switches, saltation matrices)
};

struct FrequencyResponseOptions {
  PeriodicMethod method{PeriodicMethod::kHarmonicBalance};
  double omega_min{0.85};  ///< start of the sweep (the branch starts on its unique solution)
  double omega_max{1.1};   ///< end of the sweep
  HarmonicBalanceOptions harmonic_balance{};
  ShootingOptions shooting{};
  /// Continuation settings; lambda_min/lambda_max are taken from omega_min/omega_max, and
  /// harmonic balance's max_tangent_angle from harmonic_balance_tangent_angle.
  ContinuationOptions continuation{};
  /// Harmonic balance's largest turn of the tangent per step (rad); shooting's curves keep
  /// continuation.max_tangent_angle (0.6), their correctors working on noisy residuals.
  /// Harmonic balance's residuals are exact to rounding and its correctors converge from
  /// further: the benchmark curve takes 22 points and 192 evaluations at 0.8 against 24 and
  /// 207 at 0.6 (5.5 % fewer instructions), with the same folds.
  double harmonic_balance_tangent_angle{0.8};
  bool stability{true};    ///< Hill's method at every point (hill_harmonics > 0)
  /// Stop once two folds are located (the jumps query), instead of running to the end.
  bool stop_after_two_folds{false};
  /// Trace from omega_max down instead of from omega_min up. From above, the first two folds
  /// are the primary resonance's wherever it leans (far left when the contact bounces), while
  /// from below the superharmonic resonances near omega = 1/2, 1/3, ... add folds of their own.
  bool from_above{false};
  /// Shooting only: segments per period (1: single shooting; > 1: MultipleShooting, whose
  /// points are reported by their first segment's state, at the section).
  int shooting_segments{1};
  /// Harmonic balance only: each fold whose orbit loses contact, where harmonic balance is
  /// off by 1e-4 or so (SPEC.md), is located again by shooting, exact there, on a short
  /// branch from the curve's nearest point 2e-3 or more before it in omega
  /// (ResponseEvent::refined_by). A fold that shooting does not locate keeps harmonic
  /// balance's values.
  bool refine_folds_by_shooting{false};

  bool IsValid(std::string* why) const;
};

/// One point of the curve, dimensionless.
struct ResponsePoint {
  double omega{};
  OrbitSummary orbit;
  bool stable{};
  bool contact_loss{};
  std::vector<std::complex<double>> exponents;    ///< Floquet exponents (Hill), if computed
  std::vector<std::complex<double>> multipliers;  ///< exp(2 pi mu / omega)
  Vector harmonics;  ///< c0, a1, b1, ... of eta (HB), or the state (eta, eta') at phase 0 (shooting)
};

/// A located special point: fold (with its jump direction), grazing, period doubling,
/// Neimark-Sacker, branch point or another stability change.
struct ResponseEvent {
  /// "fold", "grazing", "period-doubling", "neimark-sacker", "branch-point", "stability-change"
  std::string type;
  double omega{};
  OrbitSummary orbit;
  std::string jump;  ///< folds: "down" or "up" (SPEC.md)
  /// Grazing: the side in omega, along its branch, where the orbits lose contact ("below" or
  /// "above"; empty when the neighbouring points do not tell, e.g. a fold between them).
  std::string contact_loss;
  bool located{};
  double bracket{};  ///< arclength bracket of the location
  int after_point{}; ///< the event lies between points[after_point] and the next
  /// Floquet multipliers there (folds and stability changes, when stability is computed),
  /// by decreasing modulus.
  std::vector<std::complex<double>> multipliers;
  Vector state;  ///< the located orbit's unknowns (as ResponsePoint::harmonics)
  /// "shooting" for a harmonic balance fold located again by shooting (omega, orbit,
  /// multipliers and state, (eta, eta') at phase 0, are then shooting's); else empty.
  std::string refined_by;
  double unrefined_omega{NAN};  ///< a refined fold's omega by harmonic balance
};

struct FrequencyResponse {
  double sigma{}, zeta{};
  std::vector<ResponsePoint> points;
  std::vector<ResponseEvent> folds;     ///< by increasing omega
  std::vector<ResponseEvent> grazing;
  std::vector<ResponseEvent> events;    ///< all of them, along the branch
  ContinuationSummary summary;
  /// Shooting curves: the integrator's relative tolerance the curve was traced at, options'
  /// own unless a corrector failure at the integrator's noise made it retry at a tenth of it.
  double shooting_relative_tolerance{NAN};
  /// True when Newton from the linear response did not converge at the start, and the start
  /// is the orbit reached there by raising the forcing from zero at that frequency (traced
  /// by harmonic balance through any folds in the forcing).
  bool started_by_forcing_ramp{false};

  bool ok() const { return summary.ok(); }
  std::string BriefReport() const;
};

/// The period-2 orbits born at a period doubling of a shooting curve (`doubling`, an event of
/// type "period-doubling" whose state is (eta, eta') at phase zero): switches onto them off
/// the period-1 orbit along the eigenvector of the multiplier -1, then continues them in
/// omega on [omega_min, omega_max] by shooting over two forcing periods. Their multipliers are
/// those of the two-period map. Throws std::invalid_argument on bad input or an event that is
/// not a shooting period doubling; a failed switch is reported in the summary.
FrequencyResponse HertzPeriodDoubledBranch(double sigma, double zeta, const ResponseEvent& doubling,
                                           const FrequencyResponseOptions& options = {});

/// Whether the curve, traced with `options`, left its window through the bound it started
/// from (or within a step of it, where the landing on it failed): its branch turned back
/// before the window's other end (far past the cusp), and the rest of the window lies on the
/// branch traced from there (FrequencyResponseOptions::from_above reversed).
bool ReturnsToItsStart(const FrequencyResponse& response, const FrequencyResponseOptions& options);

/// SPEC.md's orbit quantities from one analysed period (shooting's orbits; no truncation).
OrbitSummary SummaryOf(const Oscillator& model, const PeriodicResponse& r);

/// Every periodic orbit at one frequency: the curve on [options.omega_min, options.omega_max]
/// (which must contain omega) is traced by shooting, from omega_min (and from omega_max too
/// when that curve folds back out of the window), each crossing of omega is solved at fixed
/// omega, and each orbit comes with its Floquet multipliers. By increasing amplitude. Throws
/// std::invalid_argument on bad input; orbits that do not converge are left out and counted
/// in *failures (if non-null).
std::vector<ResponsePoint> HertzSteadyStatesAt(double sigma, double zeta, double omega,
                                               const FrequencyResponseOptions& options = {},
                                               int* failures = nullptr);

/// The curve of any Oscillator under `load` (its omega is the continued parameter) on
/// [omega_min, omega_max], from the linear response about the static equilibrium q_static
/// (or, where Newton does not converge from it, from the orbit the forcing reaches when
/// raised from zero at the start's frequency). sigma and zeta of the result are left zero.
/// Throws std::invalid_argument on bad options.
FrequencyResponse FrequencyResponseOf(const Oscillator& model, const HarmonicLoad& load,
                                      const Vector& q_static,
                                      const FrequencyResponseOptions& options = {},
                                      ContinuationObserver* observer = nullptr);

/// The curve of eta'' + 2 zeta eta' + F(eta) = 1 + sigma cos(omega tau) on
/// [omega_min, omega_max]. Throws std::invalid_argument on bad sigma, zeta or options.
FrequencyResponse HertzFrequencyResponse(double sigma, double zeta,
                                         const FrequencyResponseOptions& options = {},
                                         ContinuationObserver* observer = nullptr);

}  // namespace hertzcont
