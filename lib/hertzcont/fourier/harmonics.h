#pragma once
/// Fourier description of a real periodic signal over one period (phase phi = omega tau):
///   x(phi) = mean + sum_k [cosine[k-1] cos(k phi) + sine[k-1] sin(k phi)],  k = 1..H.
#include <vector>

namespace hertzcont {

struct Harmonics {
  double mean{};
  std::vector<double> cosine;  ///< a_k, k = 1..H
  std::vector<double> sine;    ///< b_k, k = 1..H
  double rms_fluctuation{};    ///< rms of x - mean over the period (from all samples)

  int num_harmonics() const { return static_cast<int>(cosine.size()); }
  /// sqrt(a_k^2 + b_k^2), k >= 1.
  double Amplitude(int k) const;
  /// Phase p_k with x_k(phi) = Amplitude(k) cos(k phi - p_k), radians.
  double Phase(int k) const;
};

}  // namespace hertzcont
