#include "hertzcont/fourier/real_fft.h"

#include <fftw3.h>

#include <map>
#include <mutex>
#include <string>

#include "hertzcont/core/check.h"

namespace hertzcont {

// EmbeddedFftWisdom() is defined in the source the build generates (fft_wisdom_tool.cc).

namespace {
// FFTW's planner (plan creation and destruction) is not thread-safe: it keeps process-wide
// state of its own (FFTW manual, 5.4). Executing plans is, so only planning is serialised.
// That state is where the embedded wisdom goes, once, before the first plan: FFTW rejects the
// whole of it when the run-time FFTW or CPU registers other solvers than the build's did
// (the wisdom's header is a hash of their names), and then plans as without it.
// The wisdom's large part is imported, under the mutex, before the first plan of a size
// beyond the small part's (an import costs ~0.4 ms whatever its length, ~4 us an entry on top).
struct Planner {
  std::mutex mutex;
  bool wisdom_accepted = false;
  bool large_imported = false;
  Planner() { wisdom_accepted = Import(EmbeddedFftWisdom(false)); }
  static bool Import(const char* wisdom) {
    return *wisdom != '\0' && fftw_import_wisdom_from_string(wisdom) == 1;
  }
  void PrepareFor(int size) {  // the caller holds the mutex
    if (size <= kSmallFftWisdomSize || large_imported || !wisdom_accepted) return;
    large_imported = true;
    wisdom_accepted = Import(EmbeddedFftWisdom(true));
  }
};
Planner& ThePlanner() {
  static Planner planner;
  return planner;
}
}  // namespace

bool FftWisdomAccepted() {
  Planner& planner = ThePlanner();
  const std::lock_guard<std::mutex> lock(planner.mutex);
  return planner.wisdom_accepted;
}

// Plans made with one pair of buffers execute on any other pair of the same size and
// alignment (fftw_malloc's) through FFTW's new-array interface (FFTW manual, 4.6).
struct FftPlans::Pair {
  fftw_plan forward = nullptr;
  fftw_plan backward = nullptr;

  explicit Pair(int size) {
    double* real = fftw_alloc_real(static_cast<size_t>(size));
    fftw_complex* spectrum = fftw_alloc_complex(static_cast<size_t>(size / 2 + 1));
    {
      Planner& planner = ThePlanner();
      const std::lock_guard<std::mutex> lock(planner.mutex);
      planner.PrepareFor(size);
      // FFTW_ESTIMATE: planning cost matters at start-up; it also leaves the planning
      // buffers untouched, and involves no timing, so the embedded wisdom replays it
      // exactly. FFTW_UNALIGNED up to 64 samples: the planner then skips its alignment
      // variants (for a size planned before, 7 us per pair of plans instead of 27), and
      // at 32 the plan also runs faster (86 against 103 ns a pair). At 64 it runs 1.3x
      // slower, but a curve plans each size once and runs it a few dozen times: the
      // benchmark curve is 4 % faster with the flag up to 64 than up to 32, and 2 % with it
      // up to 128, where the plan runs 2.6x slower (docs/performance.md).
      const unsigned flags = FFTW_ESTIMATE | (size <= 64 ? FFTW_UNALIGNED : 0u);
      forward = fftw_plan_dft_r2c_1d(size, real, spectrum, flags);
      backward = fftw_plan_dft_c2r_1d(size, spectrum, real, flags);
    }
    fftw_free(spectrum);
    fftw_free(real);
  }
  ~Pair() {
    const std::lock_guard<std::mutex> lock(ThePlanner().mutex);
    fftw_destroy_plan(backward);
    fftw_destroy_plan(forward);
  }
  Pair(const Pair&) = delete;
  Pair& operator=(const Pair&) = delete;
};

struct FftPlans::State {
  mutable std::mutex mutex;
  std::map<int, std::unique_ptr<Pair>> pairs;
};

FftPlans::FftPlans() : state_(std::make_unique<State>()) {}
FftPlans::~FftPlans() = default;

const FftPlans::Pair& FftPlans::Get(int n) {
  const std::lock_guard<std::mutex> lock(state_->mutex);
  auto& pair = state_->pairs[n];
  if (!pair) pair = std::make_unique<Pair>(n);
  return *pair;
}

int FftPlans::sizes() const {
  const std::lock_guard<std::mutex> lock(state_->mutex);
  return static_cast<int>(state_->pairs.size());
}

struct RealFft::Buffers {
  int n;
  double* real;
  fftw_complex* spectrum;
  std::unique_ptr<FftPlans::Pair> own;  // when no cache was given
  const FftPlans::Pair* plans;

  Buffers(int size, FftPlans* cache)
      : n(size),
        real(fftw_alloc_real(static_cast<size_t>(size))),
        spectrum(fftw_alloc_complex(static_cast<size_t>(size / 2 + 1))),
        own(cache == nullptr ? std::make_unique<FftPlans::Pair>(size) : nullptr),
        plans(cache == nullptr ? own.get() : &cache->Get(size)) {}
  ~Buffers() {
    fftw_free(spectrum);
    fftw_free(real);
  }
  Buffers(const Buffers&) = delete;
  Buffers& operator=(const Buffers&) = delete;
};

RealFft::RealFft(int n, FftPlans* plans) {
  RequireArgument(n >= 2, "RealFft: n = " + std::to_string(n) + " must be >= 2");
  buffers_ = std::make_unique<Buffers>(n, plans);
}
RealFft::~RealFft() = default;
RealFft::RealFft(RealFft&&) noexcept = default;
RealFft& RealFft::operator=(RealFft&&) noexcept = default;

int RealFft::size() const { return buffers_->n; }
std::span<double> RealFft::real() { return {buffers_->real, static_cast<size_t>(buffers_->n)}; }
std::span<std::complex<double>> RealFft::spectrum() {
  // fftw_complex is layout-compatible with std::complex<double> (FFTW manual, 4.1.1).
  return {reinterpret_cast<std::complex<double>*>(buffers_->spectrum),
          static_cast<size_t>(buffers_->n / 2 + 1)};
}
void RealFft::Forward() {
  fftw_execute_dft_r2c(buffers_->plans->forward, buffers_->real, buffers_->spectrum);
}
void RealFft::Backward() {
  fftw_execute_dft_c2r(buffers_->plans->backward, buffers_->spectrum, buffers_->real);
}

}  // namespace hertzcont
