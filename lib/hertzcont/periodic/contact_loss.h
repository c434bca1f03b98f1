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

/// The continuation defaults of the two-parameter runs: max_step 0.02.
ContinuationOptions TwoParameterContinuation();
/// The shooting defaults of the two-parameter runs: rtol 1e-12, atol 1e-14.
ShootingOptions TwoParameterShooting();

struct TwoParameterOptions {
  PeriodicMethod method{PeriodicMethod::kHarmonicBalance};
  HarmonicBalanceOptions harmonic_balance{};  ///< hill_harmonics is not used here
  /// stability_monitor is not used here. The integrator is ten times tighter than for
  /// one-parameter curves by default: grazing orbits are checked to 1e-9, and near the
  /// jump-down fold the boundary's problem amplifies the integrator's noise ~100 times.
  ShootingOptions shooting{TwoParameterShooting()};
  /// Settings of the two-parameter runs (lambda = sigma; its bounds are set by each routine).
  /// Smaller steps than for one-parameter curves by default: the curves are drawn from them.
  ContinuationOptions continuation{TwoParameterContinuation()};
  /// Curves are traced while omega stays in [omega_min, omega_max].
  double omega_min{0.7};
  double omega_max{1.2};
  /// The boundary is traced while sigma stays below this (far from resonance it climbs to
  /// sigma ~ 1, the static load).
  double sigma_max{1.0};
  /// Harmonic balance only: sigma_star is re-solved at omega_star at three truncations
  /// beyond the boundary's and extrapolated in H (HertzSigmaStar). Off: sigma_star is the
  /// boundary's minimum at its own truncation (relative error ~ truncation_tolerance).
  bool extrapolate_sigma_star{true};
  /// HertzSigmaStar with the extrapolation: the truncation tolerance of the descent to the
  /// minimum (if looser than harmonic_balance's), which then only locates omega_star. At
  /// 1e-7 omega_star is within 1.2e-8 of shooting's and sigma_star within 2.1e-12 relative.
  double descent_truncation_tolerance{1e-7};

  bool IsValid(std::string* why) const;
};

/// One point of a two-parameter curve, with its orbit.
struct LocusPoint {
  double sigma{};
  double zeta{};
  double omega{};
  std::string jump;  ///< fold locus: "down" or "up" (SPEC.md); empty on the boundary
  double eta_min{}, eta_max{};
  Vector state;  ///< the orbit's unknowns: HB harmonics, or shooting's (eta, eta') at phase 0
};

struct FoldLocus {
  std::string parameter;  ///< "sigma" (the locus in forcing) or "zeta" (in damping)
  double zeta{};          ///< fixed damping of a locus in sigma (0 otherwise)
  double sigma{};         ///< fixed forcing of a locus in zeta (0 otherwise)
  /// Along the jump-down branch to the cusp, then along the jump-up branch from it.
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
/// std::invalid_argument on bad input; a window without folds gives no points and a note.
FoldLocus HertzFoldLocus(double zeta, double sigma_min, double sigma_max,
                         const TwoParameterOptions& options = {});

/// The same locus in (omega, zeta) at a fixed forcing sigma, for zeta in [zeta_min, zeta_max]:
/// the cusp is the largest damping with hysteresis. Harmonic balance only (the damping
/// derivative is exact there because the Hertz force is affine in zeta).
FoldLocus HertzFoldLocusInDamping(double sigma, double zeta_min, double zeta_max,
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
  /// Estimated absolute error of sigma_star where it was extrapolated in H (else 0): the
  /// difference of the last two extrapolations, which bounds the last one's error.
  double sigma_star_error{};
  /// False when no orbit grazes for any sigma <= sigma_max tried (sigma_max below sigma_star):
  /// the search for a start failed without a numerical cause (summary.message says so).
  bool grazing_found{true};
  ContinuationSummary summary;
  bool ok() const { return summary.ok(); }
};

/// The boundary for omega in [omega_min, omega_max] and sigma <= sigma_max. sigma_star is the
/// boundary's least value even where it lies outside the window: a window away from the
/// resonance's peak is reached by tracing the boundary from a start near the peak, and
/// `boundary` holds the window's points only (none where it lies above sigma_max there).
ContactLossBoundary HertzContactLossBoundary(double zeta, const TwoParameterOptions& options = {});

/// sigma_star and omega_star only: from the first grazing orbit straight down the boundary to
/// its minimum. With harmonic balance (and extrapolate_sigma_star), sigma_star is then
/// re-solved at the located omega_star, which the boundary's stationarity there makes
/// harmless to second order, at H, 1.25 H and 1.25^2 H (H >= 32, 16 samples per harmonic),
/// and extrapolated with the grazing orbit's rate sigma(H) - sigma_star ~ H^-5
/// (docs/theory.md §10): about 1e-11 relative. Throws std::invalid_argument on bad input.
ContactLossBoundary HertzSigmaStar(double zeta, const TwoParameterOptions& options = {});

/// sigma_star for each zeta, in `threads` threads (one task per zeta); the result is the same
/// whatever the thread count. Throws std::invalid_argument on bad input.
std::vector<ContactLossBoundary> HertzSigmaStarMap(const std::vector<double>& zetas,
                                                   const TwoParameterOptions& options = {},
                                                   int threads = 1);

}  // namespace hertzcont
