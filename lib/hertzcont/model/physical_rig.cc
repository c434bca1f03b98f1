#include "hertzcont/model/physical_rig.h"

#include <cmath>
#include <numbers>

#include "hertzcont/core/check.h"

namespace hertzcont {
namespace {

bool MaterialIsValid(const Material& m, const std::string& which, std::string* why) {
  return CheckField(std::isfinite(m.youngs_modulus) && m.youngs_modulus > 0.0,
                    which + ".youngs_modulus", m.youngs_modulus, "be > 0 (Pa)", why) &&
         CheckField(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5, which + ".poisson_ratio",
                    m.poisson_ratio, "lie in (-1, 0.5)", why);
}

constexpr double kPaperDampingC = 208.0;        // kg/s, measured at 2R = 12 mm
constexpr double kPaperDampingRadius = 6e-3;    // m

}  // namespace

bool PhysicalRig::IsValid(std::string* why) const {
  return CheckField(std::isfinite(sphere_radius) && sphere_radius > 0.0, "sphere_radius",
                    sphere_radius, "be > 0 (m)", why) &&
         CheckField(std::isfinite(mass) && mass > 0.0, "mass", mass, "be > 0 (kg)", why) &&
         CheckField(std::isfinite(gravity) && gravity > 0.0, "gravity", gravity, "be > 0 (m/s^2)",
                    why) &&
         MaterialIsValid(sphere, "sphere", why) && MaterialIsValid(plane, "plane", why) &&
         CheckField(!damping || (std::isfinite(*damping) && *damping >= 0.0), "damping",
                    damping.value_or(0.0), "be >= 0 (kg/s)", why);
}

RigScales ReduceRig(const PhysicalRig& rig) {
  RequireValid(rig, "rig");
  RigScales s;
  const auto compliance = [](const Material& m) {
    return (1.0 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus;
  };
  s.effective_modulus = 1.0 / (compliance(rig.sphere) + compliance(rig.plane));
  const double hertz_k = 4.0 / 3.0 * s.effective_modulus * std::sqrt(rig.sphere_radius);
  // The paper prints k = 4 E sqrt(R) / (3 (1 - nu^2)): E* of a sphere on a rigid plane, twice
  // Hertz's value for identical materials. It is kept for reproducing the paper's figures.
  s.k = rig.constant == HertzConstant::kPaper
            ? 4.0 / 3.0 * std::sqrt(rig.sphere_radius) / compliance(rig.sphere)
            : hertz_k;
  s.k_prime = s.k / (2.0 * std::numbers::sqrt2);
  s.static_load = rig.mass * rig.gravity;
  s.z0 = std::cbrt(std::pow(s.static_load / s.k_prime, 2.0));
  s.omega_n = std::sqrt(1.5 * std::sqrt(s.z0) * s.k_prime / rig.mass);
  s.f_n = s.omega_n / (2.0 * std::numbers::pi);
  if (rig.damping) {
    s.zeta = *rig.damping / (2.0 * rig.mass * s.omega_n);
  } else {
    s.zeta = PaperDampingRatio(rig);
    s.zeta_from_paper = true;
  }
  return s;
}

double PaperDampingRatio(const PhysicalRig& rig) {
  PhysicalRig measured = rig;
  measured.sphere_radius = kPaperDampingRadius;
  measured.damping = kPaperDampingC;
  const double zeta_measured = ReduceRig(measured).zeta;
  return zeta_measured * std::cbrt(rig.sphere_radius / kPaperDampingRadius);
}

double PaperSigma() { return std::numbers::sqrt2 * kPaperForcingRms; }

}  // namespace hertzcont
