#include "hertzcont/fourier/harmonic_analyzer.h"

#include <fftw3.h>

#include <cmath>
#include <string>

#include "hertzcont/core/check.h"

namespace hertzcont {

double Harmonics::Amplitude(int k) const { return std::hypot(cosine.at(k - 1), sine.at(k - 1)); }

double Harmonics::Phase(int k) const { return std::atan2(sine.at(k - 1), cosine.at(k - 1)); }

struct HarmonicAnalyzer::Plan {
  int n;
  double* input;
  fftw_complex* output;
  fftw_plan plan;

  explicit Plan(int size)
      : n(size),
        input(fftw_alloc_real(static_cast<size_t>(size))),
        output(fftw_alloc_complex(static_cast<size_t>(size / 2 + 1))),
        // FFTW_ESTIMATE: planning must not cost more than the few transforms a run makes.
        plan(fftw_plan_dft_r2c_1d(size, input, output, FFTW_ESTIMATE)) {}
  ~Plan() {
    fftw_destroy_plan(plan);
    fftw_free(output);
    fftw_free(input);
  }
  Plan(const Plan&) = delete;
  Plan& operator=(const Plan&) = delete;
};

HarmonicAnalyzer::HarmonicAnalyzer(int num_samples) {
  std::string why;
  RequireArgument(CheckField(num_samples >= 2, "num_samples", num_samples, "be >= 2", &why), why);
  plan_ = std::make_unique<Plan>(num_samples);
}

HarmonicAnalyzer::~HarmonicAnalyzer() = default;
HarmonicAnalyzer::HarmonicAnalyzer(HarmonicAnalyzer&&) noexcept = default;
HarmonicAnalyzer& HarmonicAnalyzer::operator=(HarmonicAnalyzer&&) noexcept = default;

int HarmonicAnalyzer::num_samples() const { return plan_->n; }

Harmonics HarmonicAnalyzer::Analyze(std::span<const double> samples, int num_harmonics) const {
  const int n = plan_->n;
  RequireArgument(static_cast<int>(samples.size()) == n,
                  "HarmonicAnalyzer: got " + std::to_string(samples.size()) + " samples, planned " +
                      std::to_string(n));
  RequireArgument(num_harmonics >= 0 && 2 * num_harmonics < n,
                  "HarmonicAnalyzer: num_harmonics = " + std::to_string(num_harmonics) +
                      " must be >= 0 and below num_samples/2 = " + std::to_string(n / 2));
  std::copy(samples.begin(), samples.end(), plan_->input);
  fftw_execute(plan_->plan);

  Harmonics h;
  h.mean = plan_->output[0][0] / n;
  h.cosine.resize(static_cast<size_t>(num_harmonics));
  h.sine.resize(static_cast<size_t>(num_harmonics));
  for (int k = 1; k <= num_harmonics; ++k) {
    h.cosine[static_cast<size_t>(k - 1)] = 2.0 * plan_->output[k][0] / n;
    h.sine[static_cast<size_t>(k - 1)] = -2.0 * plan_->output[k][1] / n;
  }
  double sum = 0.0;
  for (double x : samples) sum += (x - h.mean) * (x - h.mean);
  h.rms_fluctuation = std::sqrt(sum / n);
  return h;
}

}  // namespace hertzcont
