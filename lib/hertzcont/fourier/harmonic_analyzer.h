#pragma once
/// Harmonics of uniformly sampled periodic signals by FFTW's real-to-complex transform. The plan
/// is made once at construction; Analyze() only executes it.
#include <memory>
#include <span>

#include "hertzcont/fourier/harmonics.h"

namespace hertzcont {

class HarmonicAnalyzer {
 public:
  /// num_samples >= 2 uniform samples per period, phi_j = 2 pi j / num_samples, j = 0..N-1.
  explicit HarmonicAnalyzer(int num_samples);
  ~HarmonicAnalyzer();
  HarmonicAnalyzer(HarmonicAnalyzer&&) noexcept;
  HarmonicAnalyzer& operator=(HarmonicAnalyzer&&) noexcept;
  HarmonicAnalyzer(const HarmonicAnalyzer&) = delete;
  HarmonicAnalyzer& operator=(const HarmonicAnalyzer&) = delete;

  int num_samples() const;
  /// Harmonics 1..num_harmonics of the samples; num_harmonics < num_samples / 2 (below Nyquist).
  /// Throws std::invalid_argument on a size mismatch or too many harmonics.
  Harmonics Analyze(std::span<const double> samples, int num_harmonics) const;

 private:
  struct Plan;
  std::unique_ptr<Plan> plan_;
};

}  // namespace hertzcont
