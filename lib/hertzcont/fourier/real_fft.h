#pragma once
/// A forward/backward real FFT pair of one size with its own buffers (FFTW plans made once at
/// construction, or borrowed from an FftPlans cache; Forward()/Backward() only execute them).
/// Unnormalised, FFTW's conventions:
///   spectrum[m] = sum_j real[j] e^{-2 pi i j m / n},  m = 0..n/2,
///   Backward: real[j] = sum_{m=0}^{n-1} spectrum[m] e^{+2 pi i j m / n} (Hermitian extension).
#include <complex>
#include <memory>
#include <span>

namespace hertzcont {

class FftPlans;

class RealFft {
 public:
  /// n >= 2. With `plans`, the plans of size n come from that cache (made there once, for
  /// every RealFft that asks; it must outlive this object), else this object makes its own.
  explicit RealFft(int n, FftPlans* plans = nullptr);
  ~RealFft();
  RealFft(RealFft&&) noexcept;
  RealFft& operator=(RealFft&&) noexcept;
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;

  int size() const;
  std::span<double> real();                 ///< n samples
  std::span<std::complex<double>> spectrum();  ///< n/2 + 1 bins
  void Forward();   ///< real -> spectrum
  void Backward();  ///< spectrum -> real (the spectrum is overwritten)

 private:
  struct Buffers;
  std::unique_ptr<Buffers> buffers_;
};

/// Whether FFTW took the wisdom built into the library (the planner's choices for the sample
/// counts harmonic balance uses, 16 to 16384, made by the FFTW linked at build time). When
/// it did, planning those sizes takes microseconds instead of milliseconds; when it did not
/// (another FFTW or CPU at run time), FFTW plans as usual, to the same transforms.
bool FftWisdomAccepted();
/// The largest size of the wisdom's small part, imported before the first plan; the large
/// part only before the first plan of a larger size.
inline constexpr int kSmallFftWisdomSize = 256;
/// That wisdom's small or large part, as FFTW's text (fftw_import_wisdom_from_string); empty
/// in the tool that makes it.
const char* EmbeddedFftWisdom(bool large = false);

/// A cache of FFTW plans by size, owned by the caller and shared by the problems it is given
/// to (HarmonicBalanceOptions::fft_plans), so that tracing many curves plans each size once:
/// FFTW's planner costs ~8 us per plan of a size it has planned before (and far more for a
/// new one without wisdom), two per size, about a tenth of a benchmark curve. Thread-safe;
/// the plans live as long as the cache.
class FftPlans {
 public:
  FftPlans();
  ~FftPlans();
  FftPlans(const FftPlans&) = delete;
  FftPlans& operator=(const FftPlans&) = delete;

  struct Pair;
  /// The plans of size n (made at the first request).
  const Pair& Get(int n);
  int sizes() const;  ///< how many sizes have been planned

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace hertzcont
