#pragma once
/// Harmonics of uniformly sampled periodic signals by FFTW's real-to-complex transform. The plan
/// is made once at construction; Analyze() only executes it.
#include <span>

#include "hertzcont/fourier/harmonics.h"
#include "hertzcont/fourier/real_fft.h"

namespace hertzcont {

class HarmonicAnalyzer {
 public:
  /// num_samples >= 2 uniform samples per period, phi_j = 2 pi j / num_samples, j = 0..N-1.
  explicit HarmonicAnalyzer(int num_samples);
  int num_samples() const;
  /// Harmonics 1..num_harmonics of the samples; num_harmonics < num_samples / 2 (below Nyquist).
  /// Throws std::invalid_argument on a size mismatch or too many harmonics.
  Harmonics Analyze(std::span<const double> samples, int num_harmonics) const;

 private:
  // Analyze() is logically const: it only runs the transform on the transform's own buffers.
  mutable RealFft fft_;
};

}  // namespace hertzcont
