#include "hertzcont/fourier/real_fft.h"

#include <fftw3.h>

#include <mutex>
#include <string>

#include "hertzcont/core/check.h"

namespace hertzcont {

namespace {
// FFTW's planner (plan creation and destruction) is not thread-safe: it keeps process-wide
// state of its own (FFTW manual, 5.4). Executing plans is, so only planning is serialised.
std::mutex& PlannerMutex() {
  static std::mutex mutex;
  return mutex;
}
}  // namespace

struct RealFft::Plans {
  int n;
  double* real;
  fftw_complex* spectrum;
  fftw_plan forward;
  fftw_plan backward;

  explicit Plans(int size)
      : n(size),
        real(fftw_alloc_real(static_cast<size_t>(size))),
        spectrum(fftw_alloc_complex(static_cast<size_t>(size / 2 + 1))),
        forward(nullptr),
        backward(nullptr) {
    const std::lock_guard<std::mutex> lock(PlannerMutex());
    // FFTW_ESTIMATE: planning cost matters at start-up (a whole jumps run is ~1 ms).
    forward = fftw_plan_dft_r2c_1d(size, real, spectrum, FFTW_ESTIMATE);
    backward = fftw_plan_dft_c2r_1d(size, spectrum, real, FFTW_ESTIMATE);
  }
  ~Plans() {
    const std::lock_guard<std::mutex> lock(PlannerMutex());
    fftw_destroy_plan(backward);
    fftw_destroy_plan(forward);
    fftw_free(spectrum);
    fftw_free(real);
  }
  Plans(const Plans&) = delete;
  Plans& operator=(const Plans&) = delete;
};

RealFft::RealFft(int n) {
  RequireArgument(n >= 2, "RealFft: n = " + std::to_string(n) + " must be >= 2");
  plans_ = std::make_unique<Plans>(n);
}
RealFft::~RealFft() = default;
RealFft::RealFft(RealFft&&) noexcept = default;
RealFft& RealFft::operator=(RealFft&&) noexcept = default;

int RealFft::size() const { return plans_->n; }
std::span<double> RealFft::real() { return {plans_->real, static_cast<size_t>(plans_->n)}; }
std::span<std::complex<double>> RealFft::spectrum() {
  // fftw_complex is layout-compatible with std::complex<double> (FFTW manual, 4.1.1).
  return {reinterpret_cast<std::complex<double>*>(plans_->spectrum),
          static_cast<size_t>(plans_->n / 2 + 1)};
}
void RealFft::Forward() { fftw_execute(plans_->forward); }
void RealFft::Backward() { fftw_execute(plans_->backward); }

}  // namespace hertzcont
