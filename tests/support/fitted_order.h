#pragma once
// Test support: the order p of an error e ~ C x^p, by least squares on log|e| against log x.
#include <cmath>
#include <vector>

namespace hertzcont::testing_support {

inline double FittedOrder(const std::vector<double>& x, const std::vector<double>& errors) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const double lx = std::log(x[i]), ly = std::log(std::abs(errors[i]));
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace hertzcont::testing_support
