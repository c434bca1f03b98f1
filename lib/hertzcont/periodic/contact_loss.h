#pragma once
/// Two-parameter continuation for the Hertz contact: the locus of the jump frequencies in the
/// (omega, sigma) plane with its cusp, and the contact-loss boundary sigma_c(omega) of grazing
/// orbits with its minimum (sigma_star, omega_star). All quantities dimensionless (SPEC.md).
#include <string>
#include <vector>

#include "hertzcont/continuation/branch.h"
#include "hertzcont/continuation/continuation_options.h"
#include "hertzcont/periodic/frequency_response.h"

namespace hertzcont {

struct TwoParameterOptions {
  PeriodicMethod method{PeriodicMethod::kHarmonicBalance};
  HarmonicBalanceOptions harmonic_balance{};  ///< hill_harmonics is not used here
  ShootingOptions shooting{};                 ///< stability_monitor is not used here
  /// Settings of the two-parameter runs (lambda = sigma; its bounds are set by each routine).
  ContinuationOptions continuation{};
  /// Curves are traced while omega stays in [omega_min, omega_max].
  double omega_min{0.7};
  double omega_max{1.2};
  /// The boundary is traced while sigma stays below this (far from resonance it climbs to
  /// sigma ~ 1, the static load).
  double sigma_max{1.0};

  bool IsValid(std::string* why) const;
};

/// One point of a two-parameter curve, with its orbit.
struct LocusPoint {
  double sigma{};
  double omega{};
  std::string jump;  ///< fold locus: "down" or "up" (SPEC.md); empty on the boundary
  double eta_min{}, eta_max{};
  Vector state;  ///< the orbit's unknowns: HB harmonics, or shooting's (eta, eta') at phase 0
};

struct FoldLocus {
  double zeta{};
  /// From sigma_max down the jump-down branch, through the cusp, up the jump-up branch.
  std::vector<LocusPoint> points;
  bool has_cusp{};
  LocusPoint cusp;         ///< where the two folds meet (if has_cusp)
  double cusp_mismatch{};  ///< |difference| of the cusp located from either branch (omega)
  /// Where a fold orbit starts to lose contact (with harmonic balance the locus ends there).
  std::vector<LocusPoint> grazing;
  std::string note;             ///< why the locus ends short of sigma_max, if it does
  ContinuationSummary summary;  ///< accumulated over the runs; message of the first failure
  bool ok() const { return summary.ok(); }
};

/// Folds of the primary resonance for sigma in [sigma_min, sigma_max], by continuation of the
/// fold system from the two folds of a one-parameter curve inside the window. Throws
/// std::invalid_argument on bad input; a window without folds is reported in the summary.
FoldLocus HertzFoldLocus(double zeta, double sigma_min, double sigma_max,
                         const TwoParameterOptions& options = {});

struct ContactLossBoundary {
  double zeta{};
  double sigma_star{};  ///< the smallest forcing at which a primary-resonance orbit grazes
  double omega_star{};
  /// Grazing orbits along the boundary, by arclength (omega need not be monotone).
  std::vector<LocusPoint> boundary;
  /// The boundary's local extrema in sigma (sigma_star is the smallest minimum).
  std::vector<LocusPoint> extrema;
  double small_damping_estimate{};  ///< sigma_star from the energy balance, zeta -> 0
  ContinuationSummary summary;
  bool ok() const { return summary.ok(); }
};

/// The boundary for omega in [omega_min, omega_max] and sigma <= sigma_max.
ContactLossBoundary HertzContactLossBoundary(double zeta, const TwoParameterOptions& options = {});

/// sigma_star and omega_star only: from the first grazing orbit straight down the boundary to
/// its minimum. Throws std::invalid_argument on bad input.
ContactLossBoundary HertzSigmaStar(double zeta, const TwoParameterOptions& options = {});

/// sigma_star for each zeta, in `threads` threads (one task per zeta); the result is the same
/// whatever the thread count. Throws std::invalid_argument on bad input.
std::vector<ContactLossBoundary> HertzSigmaStarMap(const std::vector<double>& zetas,
                                                   const TwoParameterOptions& options = {},
                                                   int threads = 1);

}  // namespace hertzcont
