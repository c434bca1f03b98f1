#include "hertzcont/fourier/harmonic_analyzer.h"

#include <cmath>
#include <string>

#include "hertzcont/core/check.h"

namespace hertzcont {

double Harmonics::Amplitude(int k) const { return std::hypot(cosine.at(k - 1), sine.at(k - 1)); }

double Harmonics::Phase(int k) const { return std::atan2(sine.at(k - 1), cosine.at(k - 1)); }

namespace {

int CheckedSize(int num_samples) {
  std::string why;
  RequireArgument(CheckField(num_samples >= 2, "num_samples", num_samples, "be >= 2", &why), why);
  return num_samples;
}

}  // namespace

HarmonicAnalyzer::HarmonicAnalyzer(int num_samples) : fft_(CheckedSize(num_samples)) {}

int HarmonicAnalyzer::num_samples() const { return fft_.size(); }

Harmonics HarmonicAnalyzer::Analyze(std::span<const double> samples, int num_harmonics) const {
  const int n = fft_.size();
  RequireArgument(static_cast<int>(samples.size()) == n,
                  "HarmonicAnalyzer: got " + std::to_string(samples.size()) + " samples, planned " +
                      std::to_string(n));
  RequireArgument(num_harmonics >= 0 && 2 * num_harmonics < n,
                  "HarmonicAnalyzer: num_harmonics = " + std::to_string(num_harmonics) +
                      " must be >= 0 and below num_samples/2 = " + std::to_string(n / 2));
  std::copy(samples.begin(), samples.end(), fft_.real().begin());
  fft_.Forward();
  const auto spectrum = fft_.spectrum();

  Harmonics h;
  h.mean = spectrum[0].real() / n;
  h.cosine.resize(static_cast<size_t>(num_harmonics));
  h.sine.resize(static_cast<size_t>(num_harmonics));
  for (int k = 1; k <= num_harmonics; ++k) {
    h.cosine[static_cast<size_t>(k - 1)] = 2.0 * spectrum[static_cast<size_t>(k)].real() / n;
    h.sine[static_cast<size_t>(k - 1)] = -2.0 * spectrum[static_cast<size_t>(k)].imag() / n;
  }
  double sum = 0.0;
  for (double x : samples) sum += (x - h.mean) * (x - h.mean);
  h.rms_fluctuation = std::sqrt(sum / n);
  return h;
}

}  // namespace hertzcont
