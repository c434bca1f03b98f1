#include "hertzcont/model/physical_rig.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace hertzcont {
namespace {

TEST(PhysicalRig, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(PhysicalRig{}.IsValid(&why)) << why;
}

// Hand calculation, steel E = 210 GPa, nu = 0.3, M = 10.4 kg, g = 9.81:
//   E* = E / (2 (1 - nu^2)) = 210e9 / 1.82 = 1.153846154e11 Pa
//   Fs = 10.4 * 9.81 = 102.024 N
//   R = 5 mm:  k = 4/3 E* sqrt(R) = 1.538461538e11 * 0.0707106781 = 1.087856586e10
//              k' = k / 2^{3/2} = 3.846153846e9;  z0 = (Fs/k')^{2/3} = (2.652624e-8)^{2/3}
//                 = 8.894409689e-6 m;  omega_N^2 = 1.5 sqrt(z0) k'/M = 1.5 * 2.982350e-3 *
//                 3.846153846e9 / 10.4 = 1.654410e6, omega_N = 1286.238688 rad/s (204.7112 Hz)
//   R = 9 mm:  k = 1.459512766e10, z0 = 7.311833523e-6, omega_N = 1418.622964 (225.7809 Hz)
//   R = 15 mm: k = 1.884222879e10, z0 = 6.167039236e-6, omega_N = 1544.691574 (245.8453 Hz)
struct HandValues {
  double radius, k, z0, omega_n, f_n;
};

TEST(PhysicalRig, MatchesHandCalculationForSeveralRadii) {
  for (const HandValues& h : {HandValues{5e-3, 1.087856586e10, 8.894409689e-6, 1286.238688,
                                         204.7112452},
                              HandValues{9e-3, 1.459512766e10, 7.311833523e-6, 1418.622964,
                                         225.7808572},
                              HandValues{15e-3, 1.884222879e10, 6.167039236e-6, 1544.691574,
                                         245.8452995}}) {
    PhysicalRig rig;
    rig.sphere_radius = h.radius;
    const RigScales s = ReduceRig(rig);
    // The hand values carry 10 significant digits.
    EXPECT_NEAR(s.effective_modulus, 1.153846154e11, 1e-9 * 1.153846154e11);
    EXPECT_NEAR(s.k, h.k, 1e-9 * h.k);
    EXPECT_NEAR(s.k_prime, h.k / std::pow(2.0, 1.5), 1e-9 * h.k);
    EXPECT_NEAR(s.static_load, 102.024, 1e-12);
    EXPECT_NEAR(s.z0, h.z0, 1e-9 * h.z0);
    EXPECT_NEAR(s.omega_n, h.omega_n, 1e-9 * h.omega_n);
    EXPECT_NEAR(s.f_n, h.f_n, 1e-9 * h.f_n);
    // Static balance: k' z0^{3/2} = Fs, and the linearised stiffness M omega_N^2 = 3/2 k' z0^{1/2}.
    EXPECT_NEAR(s.k_prime * std::pow(s.z0, 1.5), s.static_load, 1e-12 * s.static_load);
  }
}

TEST(PhysicalRig, PaperConstantIsTwiceHertzAndRaisesFrequencyByCubeRootOfTwo) {
  PhysicalRig hertz;
  hertz.sphere_radius = 5e-3;
  PhysicalRig paper = hertz;
  paper.constant = HertzConstant::kPaper;
  const RigScales h = ReduceRig(hertz);
  const RigScales p = ReduceRig(paper);
  EXPECT_NEAR(p.k / h.k, 2.0, 1e-14);
  // omega_N ~ k'^{1/3} at fixed load: the factor 2^{1/3}.
  EXPECT_NEAR(h.f_n / p.f_n, std::cbrt(0.5), 1e-14);
}

TEST(PhysicalRig, DampingRatioFromPaperMeasurement) {
  // zeta = C'' / (2 M omega_N): at 2R = 12 mm, omega_N = 1325.923423 rad/s (hand, as above),
  // so C'' = 208 kg/s gives zeta = 208 / (2 * 10.4 * 1325.923423) = 7.541913678e-3.
  PhysicalRig rig;
  rig.sphere_radius = 6e-3;
  rig.damping = 208.0;
  const RigScales s = ReduceRig(rig);
  EXPECT_NEAR(s.zeta, 7.541913678e-3, 1e-12);
  EXPECT_FALSE(s.zeta_from_paper);
  // Unset damping: the same measurement carried by zeta ~ R^{1/3} (section 3.3.3).
  rig.damping.reset();
  EXPECT_NEAR(ReduceRig(rig).zeta, 7.541913678e-3, 1e-12);
  rig.sphere_radius = 9e-3;
  EXPECT_NEAR(ReduceRig(rig).zeta, 7.541913678e-3 * std::cbrt(1.5), 1e-12);
  EXPECT_TRUE(ReduceRig(rig).zeta_from_paper);
}

TEST(PhysicalRig, UnitConversionsInvertTheScaling) {
  const RigScales s = ReduceRig(PhysicalRig{});
  EXPECT_NEAR(s.Displacement(1.5), s.z0, 1e-20);  // eta = 3/2 z / z0
  EXPECT_DOUBLE_EQ(s.FrequencyHz(1.0), s.f_n);
  EXPECT_DOUBLE_EQ(s.Load(1.0), s.static_load);
  EXPECT_NEAR(PaperSigma(), 0.018 * std::sqrt(2.0), 1e-16);
}

TEST(PhysicalRig, RejectsBadFieldsNamingThem) {
  PhysicalRig rig;
  rig.sphere_radius = -1e-3;
  std::string why;
  EXPECT_FALSE(rig.IsValid(&why));
  EXPECT_EQ(why, "sphere_radius = -0.001 must be > 0 (m)");
  EXPECT_THROW(ReduceRig(rig), std::invalid_argument);
  rig = PhysicalRig{};
  rig.plane.poisson_ratio = 0.5;
  EXPECT_FALSE(rig.IsValid(&why));
  EXPECT_EQ(why, "plane.poisson_ratio = 0.5 must lie in (-1, 0.5)");
  rig = PhysicalRig{};
  rig.damping = -3.0;
  EXPECT_FALSE(rig.IsValid(&why));
  EXPECT_EQ(why, "damping = -3 must be >= 0 (kg/s)");
}

}  // namespace
}  // namespace hertzcont
