#pragma once
/// The paper's plane-sphere-plane rig in SI units (section 2.1) and its reduction to the
/// dimensionless model of SPEC.md: two identical Hertz contacts in series under the weight M g.
#include <optional>
#include <string>

namespace hertzcont {

/// An isotropic elastic material.
struct Material {
  std::string name{"100C6"};
  double youngs_modulus{210e9};  ///< Pa
  double poisson_ratio{0.3};     ///< dimensionless, in (-1, 0.5)
};

/// Which contact constant k in F = k delta^{3/2}: Hertz's 4/3 E* sqrt(R) (the default) or the
/// paper's printed 4 E sqrt(R) / (3 (1 - nu^2)), which is twice Hertz's for identical materials.
enum class HertzConstant { kHertz, kPaper };

/// Physical description of the rig; defaults are the paper's (M = 10.4 kg, 2R = 18 mm steel).
struct PhysicalRig {
  double sphere_radius{9e-3};  ///< R, m
  double mass{10.4};           ///< moving mass M, kg
  Material sphere{};           ///< sphere material
  Material plane{};            ///< plane material
  HertzConstant constant{HertzConstant::kHertz};
  double gravity{9.81};            ///< m/s^2; the static load is Fs = M g
  std::optional<double> damping;   ///< total viscous damping C'', kg/s; unset: see DampingRatio

  bool IsValid(std::string* why) const;
};

/// The rig reduced to the model: constants and scales of the dimensionless equation.
struct RigScales {
  double effective_modulus{};  ///< E*, Pa (1/E* = (1-nu_s^2)/E_s + (1-nu_p^2)/E_p)
  double k{};                  ///< one contact, N/m^{3/2}
  double k_prime{};            ///< two contacts in series, 2^{-3/2} k, N/m^{3/2}
  double static_load{};        ///< Fs = M g, N
  double z0{};                 ///< static approach, m
  double omega_n{};            ///< linearised contact natural frequency, rad/s
  double f_n{};                ///< omega_n / (2 pi), Hz
  double zeta{};               ///< damping ratio C''/(2 M omega_n)
  bool zeta_from_paper{};      ///< true when zeta is the paper's C'' = 208 kg/s scaled (no damping)

  /// Displacement z in m for a dimensionless eta (eta = 3/2 z/z0).
  double Displacement(double eta) const { return 2.0 / 3.0 * eta * z0; }
  /// Frequency in Hz for a dimensionless omega.
  double FrequencyHz(double omega) const { return omega * f_n; }
  /// Load in N for a normalised load f (f = F / Fs).
  double Load(double f) const { return f * static_load; }
};

/// Reduces a rig to its scales. Throws std::invalid_argument if !rig.IsValid().
RigScales ReduceRig(const PhysicalRig& rig);

/// The paper's damping measurement: C'' = 208 kg/s at 2R = 12 mm (section 3.3.2), carried to
/// other radii by zeta ~ R^{1/3} (section 3.3.3), the other rig data held fixed.
double PaperDampingRatio(const PhysicalRig& rig);

/// Forcing of the paper's forced experiments, (Fe)rms/Fs = 0.018: sigma is the amplitude.
inline constexpr double kPaperForcingRms = 0.018;
double PaperSigma();

}  // namespace hertzcont
