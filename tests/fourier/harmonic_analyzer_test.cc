#include "hertzcont/fourier/harmonic_analyzer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace hertzcont {
namespace {

TEST(HarmonicAnalyzer, RecoversASyntheticMultiHarmonicSignalExactly) {
  // A band-limited signal below Nyquist is represented exactly by its samples: the recovered
  // coefficients may differ from the true ones by rounding only.
  const int n = 64;
  const double mean = 1.25;
  const std::vector<double> a{0.5, -0.1, 0.0, 0.02, 1e-6};
  const std::vector<double> b{-0.3, 0.05, 0.07, 0.0, -2e-6};
  std::vector<double> samples(n);
  for (int j = 0; j < n; ++j) {
    const double phi = 2.0 * M_PI * j / n;
    double x = mean;
    for (size_t k = 1; k <= a.size(); ++k) {
      x += a[k - 1] * std::cos(static_cast<double>(k) * phi) +
           b[k - 1] * std::sin(static_cast<double>(k) * phi);
    }
    samples[static_cast<size_t>(j)] = x;
  }
  const HarmonicAnalyzer analyzer(n);
  const Harmonics h = analyzer.Analyze(samples, 8);
  EXPECT_NEAR(h.mean, mean, 1e-15);
  double power = 0.0;
  for (size_t k = 1; k <= 8; ++k) {
    const double ak = k <= a.size() ? a[k - 1] : 0.0;
    const double bk = k <= b.size() ? b[k - 1] : 0.0;
    EXPECT_NEAR(h.cosine[k - 1], ak, 1e-15) << k;
    EXPECT_NEAR(h.sine[k - 1], bk, 1e-15) << k;
    power += 0.5 * (ak * ak + bk * bk);
  }
  // Parseval: the rms of the fluctuation from the samples equals sqrt(sum (a^2 + b^2) / 2).
  EXPECT_NEAR(h.rms_fluctuation, std::sqrt(power), 1e-15);
  EXPECT_NEAR(h.Amplitude(1), std::hypot(0.5, 0.3), 1e-15);
  EXPECT_NEAR(h.Phase(1), std::atan2(-0.3, 0.5), 1e-14);
}

TEST(HarmonicAnalyzer, PlanIsReusedAcrossSignals) {
  const HarmonicAnalyzer analyzer(16);
  std::vector<double> cosine(16), sine(16);
  for (int j = 0; j < 16; ++j) {
    cosine[static_cast<size_t>(j)] = std::cos(2.0 * M_PI * 3 * j / 16);
    sine[static_cast<size_t>(j)] = std::sin(2.0 * M_PI * 2 * j / 16);
  }
  EXPECT_NEAR(analyzer.Analyze(cosine, 7).cosine[2], 1.0, 1e-15);
  EXPECT_NEAR(analyzer.Analyze(sine, 7).sine[1], 1.0, 1e-15);
  EXPECT_NEAR(analyzer.Analyze(cosine, 7).Amplitude(2), 0.0, 1e-15);
}

TEST(HarmonicAnalyzer, RejectsSizeMismatchAndHarmonicsAtNyquist) {
  const HarmonicAnalyzer analyzer(16);
  const std::vector<double> samples(15, 0.0);
  EXPECT_THROW(analyzer.Analyze(samples, 3), std::invalid_argument);
  const std::vector<double> right(16, 0.0);
  EXPECT_THROW(analyzer.Analyze(right, 8), std::invalid_argument);
  EXPECT_THROW(HarmonicAnalyzer(1), std::invalid_argument);
}

}  // namespace
}  // namespace hertzcont
