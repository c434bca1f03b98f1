#pragma once
/// Exact undamped backbone of the Hertz contact (paper eq. 8-11): the free vibration that starts
/// at eta = -alpha, eta' = 0, its period, frequency and maximum, by a singularity-free quadrature.
#include <string>

namespace hertzcont {

struct ExactBackboneOptions {
  double tolerance{1e-15};   ///< relative change of the period between two levels, >= 1e-15
  int max_nodes{1 << 16};    ///< quadrature nodes at most (>= 8)

  bool IsValid(std::string* why) const;
};

/// One point of the backbone, dimensionless.
struct BackbonePoint {
  double alpha{};    ///< -eta at the compression minimum (0 < alpha <= 3/2)
  double eta_max{};  ///< eta at the other turning point
  double period{};   ///< tau_0 = omega_N T_0
  double omega0{};   ///< 2 pi / tau_0, the free frequency over omega_N
  int nodes{};       ///< quadrature nodes used
  bool converged{};  ///< the period met the tolerance within max_nodes
};

/// Throws std::invalid_argument unless 0 < alpha <= 3/2 and the options are valid.
BackbonePoint ExactBackbone(double alpha, const ExactBackboneOptions& options = {});

/// Energy level H0 of the free motion from eta = -alpha (paper eq. 9).
double BackboneEnergy(double alpha);

}  // namespace hertzcont
