#pragma once
/// Multiple-scales results for the cubic Taylor model of the contact (paper eq. 5 and 12):
///   eta'' + 2 zeta eta' + eta + a2 eta^2 + a3 eta^3 = sigma cos(omega tau),  a2 = 1/6, a3 = -1/54.
/// Derivations in docs/theory.md. Valid for small amplitudes and small zeta, sigma.
#include <string>
#include <vector>

namespace hertzcont {

inline constexpr double kTaylorA2 = 1.0 / 6.0;
inline constexpr double kTaylorA3 = -1.0 / 54.0;
/// Backbone coefficient kappa = 3 a3 / 8 - 5 a2^2 / 12 = -1/54: omega0 = 1 + kappa a^2.
inline constexpr double kBackboneKappa = 3.0 * kTaylorA3 / 8.0 - 5.0 * kTaylorA2 * kTaylorA2 / 12.0;

/// Free undamped response from eta(0) = -alpha (paper eq. 13-15, with the sign of the
/// cos 2 omega tau term corrected so that eta(0) = -alpha; see docs/theory.md).
struct MultipleScalesFree {
  double alpha{};
  double omega0{};   ///< 1 - alpha^2/54 (eq. 14)
  double eta_max{};  ///< alpha - alpha^2/9 + alpha^3/81 (eq. 15)
  double mean{};     ///< constant term -(alpha^2/12 - alpha^3/108)
  double h1{};       ///< coefficient of cos(omega0 tau): -(alpha - alpha^2/18 + alpha^3/162)
  double h2{};       ///< coefficient of cos(2 omega0 tau): alpha^2/36 - alpha^3/324

  /// eta(tau) of eq. 13.
  double Eta(double tau) const;
};

/// Throws std::invalid_argument unless 0 < alpha <= 3/2.
MultipleScalesFree FreeMultipleScales(double alpha);

/// One steady state of the forced relation: fundamental amplitude a of eta at frequency omega.
struct MultipleScalesState {
  double omega{};
  double amplitude{};  ///< a, fundamental amplitude of eta
  double eta_max{};    ///< a - a^2/18 (second-order reconstruction)
  double eta_min{};    ///< -a - a^2/18
};

/// A fold of the forced multiple-scales curve.
struct MultipleScalesFold {
  double omega{};
  double amplitude{};
  std::string jump;  ///< "down" at the lower frequency, "up" at the higher (SPEC.md)
};

/// First-order primary-resonance relation  a^2 [zeta^2 + (omega - 1 - kappa a^2)^2] = (sigma/2)^2.
class ForcedMultipleScales {
 public:
  /// sigma > 0 forcing amplitude, zeta > 0 damping ratio; throws std::invalid_argument otherwise.
  ForcedMultipleScales(double sigma, double zeta);

  /// The one or three steady states at omega, by increasing amplitude.
  std::vector<MultipleScalesState> StatesAt(double omega) const;
  /// The frequencies (one per branch sign, lower first) at which the amplitude is a;
  /// empty when a > sigma / (2 zeta), the peak amplitude.
  std::vector<double> FrequenciesAt(double amplitude) const;
  /// The two folds (lower omega first), empty below the cusp.
  std::vector<MultipleScalesFold> Folds() const;
  /// Forcing at which the two folds are born (the cusp) for this zeta:
  /// sigma_cusp = 2 sqrt(8 zeta^3 / (3 sqrt 3 |kappa|)).
  static double CuspSigma(double zeta);
  /// Its inverse: the largest damping with two folds at forcing sigma.
  static double CuspZeta(double sigma);
  /// Frequency of the cusp: 1 - sqrt(3) zeta (docs/theory.md §10).
  static double CuspOmega(double zeta);
  /// Residual of the relation, for checks: a^2 [zeta^2 + (omega - 1 - kappa a^2)^2] - sigma^2/4.
  double Residual(double omega, double amplitude) const;

  double sigma() const { return sigma_; }
  double zeta() const { return zeta_; }

 private:
  MultipleScalesState State(double omega, double amplitude) const;
  double sigma_;
  double zeta_;
};

}  // namespace hertzcont
